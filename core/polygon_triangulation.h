// Planar polygons: triangulating them with holes through CGAL's constrained
// Delaunay triangulation (in place of Shewchuk's Triangle, which the paper
// uses in Sec 6.4), for the remeshing step (core/height_field_remesh.h), the
// flat faces of the solids (core/height_field_solid.h) and the caps of print
// pieces (core/print.h); and convex hulls (build volume, print seams).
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

/// The convex hull, counter-clockwise, without collinear or repeated points
/// (fewer than 3 points: the distinct input points).
std::vector<Vec2> convexHull(std::vector<Vec2> points);

}  // namespace parting
