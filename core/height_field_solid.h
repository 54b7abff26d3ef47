// The two solids a height-field part becomes, both made the same way: the
// part's surface, vertical walls (along the fabrication direction) from its
// boundary loop(s) to a plane perpendicular to the direction, and that plane.
// In the part's fabrication frame (Z = direction) the part is a height field,
// so its projection onto the plane is its footprint, a polygon with holes
// bounded by the projected boundary loops: the plane is that polygon
// triangulated (footprintTriangulation), and the walls join each boundary
// edge to its copy in the plane. The result is closed and
// manifold with outward faces whenever the part is a height field with a
// manifold boundary (core/solid_check.h verifies it).
//   - millStock (Sec 8.2): the material *below* the surface, down to a flat
//     base; the stock a 3-axis mill cuts the part from.
//   - moldBlock (Sec 8.1, "extruding seam edges and triangulating the planar
//     back sides"): the material *above* the surface, up to a flat back; a
//     mold piece whose cavity is the part and which comes off along +Z. Its
//     walls are the seam edges extruded along the direction, so pulling the
//     piece never rubs them (Fig. 13, "mold piece with a flat base").
#pragma once

#include "core/mesh.h"

namespace parting {

/// The stock solid of `part` (frame coordinates, z up, faces counter-clockwise
/// seen from +z) with its base plane at z = `baseZ`, below every vertex.
/// Vertices 0..#part.V-1 are the part's own, then the base's; faces are the
/// part's, then the walls, then the base.
TriMesh millStock(const TriMesh& part, double baseZ);

/// The mold piece over `part` (same frame) with its back plane at z = `backZ`,
/// above every vertex. Vertices 0..#part.V-1 are the part's own, then the
/// back's; faces are the cavity (the part's faces reversed: the solid's outside there is the cast),
/// then the walls, then the back.
TriMesh moldBlock(const TriMesh& part, double backZ);

/// The footprint of a height field (frame coordinates, z up) triangulated on
/// its boundary vertices, faces counter-clockwise seen from +z, indexing the
/// part's vertices. Flattening the part's own faces instead would turn its
/// vertical faces (d.n = 0) into zero-area ones; that is the fallback when the
/// loops cannot be traced (two loops touching at a vertex) or triangulated.
std::vector<Face> footprintTriangulation(const TriMesh& part);

/// Directed boundary edges (a, b) of a mesh: edges used by one face only, in
/// that face's winding.
std::vector<std::array<int, 2>> boundaryEdges(const TriMesh& mesh);

/// The boundary edges chained into loops (vertex ids in the faces' winding);
/// empty when a vertex starts two boundary edges (two loops touching there),
/// which the chaining cannot split.
std::vector<std::vector<int>> boundaryLoops(const TriMesh& part);

}  // namespace parting
