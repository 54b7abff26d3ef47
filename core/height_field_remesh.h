// Height-field remeshing (Sec 6.4): the fallback that removes the (C1)
// violations the deformation leaves. Per part, the faces that still face away
// from the part's direction are deleted; each edge-connected deleted region
// is grown by vertex rings of faces of the same part until
//  (a) its boundary cycles, projected along d, are simple together and no two
//      of their vertices project to the same point,
//  (b) no remaining face of the part overlaps the region's new faces, nor do
//      the new faces of two regions overlap, in projection,
//  (c) the projected cycles bound a region the way the deleted faces did: an
//      outer cycle counter-clockwise seen from +d, possibly with holes (a ring
//      of faces around an island, e.g. along a seam) and touching itself at
//      vertices, so that the new faces meet the surviving ones consistently.
// The region is then triangulated in the projection plane (constrained
// Delaunay, CGAL, Epick) with the cycles' vertices and the region's interior
// vertices that already lie on a height field (their star is counter-clockwise
// in projection and no other region face covers them from above): no new
// vertices, so the surface interpolates the heights it had there (Sec 6.4)
// instead of spanning the hole with a flat lid, and every new face has d.n > 0
// whatever the heights. A new edge that already exists outside the region (a
// one-face notch of the neighbouring part) is flipped away or the region
// grows. Part boundary edges are never removed (regions do not cross them), so
// neighbouring parts stay watertight.
#pragma once

#include "core/mesh.h"
#include "core/mesh_topology.h"
#include "core/progress.h"

#include <string>
#include <vector>

namespace parting {

struct RemeshOptions {
  double margin = 0.0;              ///< faces with d.n < margin (unit normals) are deleted and remeshed
  int maxRings = 8;                 ///< vertex rings a deleted region may grow by before it counts as a failure
  double verticalTolerance = 1e-12; ///< |d.n| up to this (unit normals) is vertical: such faces are kept (their
                                    ///< projection has no area to remesh; the checker accepts d.n >= -1e-9|n|)
};

struct RemeshResult {
  TriMesh mesh;                   ///< surviving input faces in input order, then the new faces, grouped by part
                                  ///< (ascending) and region; vertices no face uses any more are removed,
                                  ///< the others keep their relative order
  std::vector<int> facePart;      ///< per output face: its part
  std::vector<int> sourceFace;    ///< per output face: the input face it is, -1 if new
  std::vector<int> sourceVertex;  ///< per output vertex: its index in the input
  int removedFaces = 0;           ///< input faces deleted (in regions that were remeshed)
  int addedFaces = 0;             ///< new faces
  int remeshedRegions = 0;        ///< regions replaced by a triangulation
  int violatingFaces = 0;         ///< output faces with d.n <= 0 that are not vertical (0 unless failures)
  std::vector<std::string> failures;  ///< one line per region that could not be fixed: part, where, why
  std::vector<int> failedParts;       ///< ascending ids of the parts with at least one such region
};

/// Remeshes every part of `deformed` (the unit-cube mesh after deformParts;
/// `topo` is its topology, which deformation does not change) so that each
/// face has d.n > 0 for its part's direction or is vertical (Sec 6.4). Regions
/// that cannot be fixed within maxRings rings, or that would take the whole
/// part, keep their faces and get a line in `failures` ("part N: K violating
/// faces near (x, y, z): reason", coordinates of `deformed`). Parts are
/// processed in parallel; the result does not depend on the thread count.
/// Throws InputError on inconsistent sizes, Cancelled via progress.
RemeshResult remeshHeightField(const TriMesh& deformed, const MeshTopology& topo, const std::vector<int>& facePart,
                               const std::vector<Vec3>& partDirection, const RemeshOptions& options = {},
                               const Progress& progress = {});

}  // namespace parting
