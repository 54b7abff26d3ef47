// Triangulating planar polygons with holes: CGAL's constrained Delaunay
// triangulation (in place of Shewchuk's Triangle, which the paper uses in
// Sec 6.4). Used by the remeshing step (core/height_field_remesh.h) and for
// the flat faces of the solids (core/height_field_solid.h).
#pragma once

#include "core/mesh.h"

#include <vector>

namespace parting {

/// Triangulates the region bounded by `cycles` (vertex ids into `points`,
/// simple and pairwise disjoint: outer loops and the holes they contain), with
/// the extra vertices `interior` (strictly inside, distinct). Faces are
/// counter-clockwise and index `points`. Returns no faces when the points are
/// not `distinctVertices + interior.size()` distinct ones (a cycle vertex
/// repeated in projection). Throws (CGAL) when constraints intersect.
std::vector<Face> triangulateCycles(const std::vector<std::vector<int>>& cycles, const std::vector<Vec2>& points,
                                    size_t distinctVertices, const std::vector<int>& interior = {});

}  // namespace parting
