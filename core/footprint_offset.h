// A height field's footprint grown by a clearance: the bottom of the solid a
// mold piece sweeps through when it is pulled, kept a clearance away from
// the pieces carved after it (core/mold.h, `--clearance`). The footprint
// (the projection of the part along its direction, a polygon with holes) is
// offset outward in the plane with Clipper (Debian's libpolyclipping, mitred
// corners: every point of the offset boundary is at least the clearance from
// the footprint), and the band between the footprint's boundary and the
// offset one is triangulated in the plane (core/polygon_triangulation.h), so
// the grown surface is again a height field and its block
// (core/height_field_solid.h, moldBlock) a valid solid, whatever the seam's
// shape. Moving the boundary vertices outward instead folds the surface
// wherever the seam is jagged on the scale of the clearance.
// The whole surface is lowered under balls of the clearance's radius centred
// on its vertices, so a piece carved by the sweep keeps the clearance from
// the sweeping piece across the walls and below the surface, steep parts
// included (between vertices, and along a seam that drops steeply in this
// frame, the true distance can be less; core/mold.cpp measures it). Where the carved piece's cavity runs on beside the seam within that
// distance (its part meets the earlier one at an inside corner), the strip is
// carved off with it: the mold reports the loss (cavity coverage).
#pragma once

#include "core/mesh.h"

#include <optional>
#include <string>

namespace parting {

/// `surface` (frame coordinates, z up; a height field: faces counter-clockwise
/// seen from +z, boundary loops simple and disjoint in projection) lowered by
/// `lift`, with a band out to its footprint offset by `clearance`: a vertex on
/// the offset boundary has the height of the nearest boundary vertex, also
/// lowered by `lift`. Then every vertex goes under the balls of radius
/// `clearance` centred on the surface's vertices (where the surface is steep,
/// a lift alone keeps almost no distance from it).
/// Vertices 0..#surface.V-1 are the surface's (lowered), then the band's;
/// faces the surface's, then the band's, all counter-clockwise seen from +z.
/// Nothing, with `problem` set, when the boundary loops cannot be traced (two
/// touch at a vertex) or the band cannot be triangulated; `clearance` must be
/// positive.
std::optional<TriMesh> offsetFootprintSurface(const TriMesh& surface, double clearance, double lift,
                                              std::string* problem);

}  // namespace parting
