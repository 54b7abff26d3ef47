// The solid a milled part is cut from (Sec 8.2): the part's height-field
// surface on top, vertical walls from its boundary loop(s) down to a flat base
// plane, and that plane as the bottom. In the part's fabrication frame
// (Z = direction) the part is a height field, so its projection onto the base
// plane is a planar triangulation of its footprint: the base is that
// triangulation flattened (same connectivity, reversed), and the walls join
// each boundary edge to its copy in the base. The result is closed and
// manifold with outward faces whenever the part is a height field with a
// manifold boundary (core/solid_check.h verifies it).
#pragma once

#include "core/mesh.h"

namespace parting {

/// The stock solid of `part` (frame coordinates, z up, faces counter-clockwise
/// seen from +z) with its base plane at z = `baseZ`, below every vertex.
/// Vertices 0..#part.V-1 are the part's own; faces are the part's, then the
/// walls, then the base.
TriMesh millStock(const TriMesh& part, double baseZ);

/// Directed boundary edges (a, b) of a mesh: edges used by one face only, in
/// that face's winding.
std::vector<std::array<int, 2>> boundaryEdges(const TriMesh& mesh);

}  // namespace parting
