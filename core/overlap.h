// Exact 2D overlap tests on projected triangles, the geometric core of (C2):
// used to mark occluded faces in candidate sets (Sec 5) and by `parting check`.
// "Overlap" always means: the interiors intersect (positive-area overlap).
// Triangles that only share an edge or a vertex, or touch along a boundary,
// do not overlap; a degenerate (zero-area) triangle overlaps nothing.
// Decisions use exact orientation predicates (CGAL's filtered Epick kernel)
// on the given double coordinates, so the result does not depend on round-off.
#pragma once

#include "core/mesh.h"

#include <array>
#include <utility>
#include <vector>

namespace parting {

/// True when triangles (a0,a1,a2) and (b0,b1,b2) overlap with positive area.
/// Either orientation is accepted for both triangles.
bool trianglesOverlap2D(const Vec2& a0, const Vec2& a1, const Vec2& a2, const Vec2& b0, const Vec2& b1,
                        const Vec2& b2);

/// True when closed segments (p0,p1) and (q0,q1) intersect in any point other
/// than an endpoint they share (shared endpoint = same coordinates).
bool segmentsIntersect2D(const Vec2& p0, const Vec2& p1, const Vec2& q0, const Vec2& q1);

/// All pairs (i, j), i < j, of triangles in `tris` (indices into `points`) that
/// overlap with positive area. Uses a uniform grid broad phase: O(n) for a
/// typical surface, never the all-pairs O(n^2). Pairs are sorted.
std::vector<std::pair<int, int>> findOverlappingTriangles(const std::vector<Vec2>& points,
                                                          const std::vector<Face>& tris);

/// Triangles of `query` that overlap with positive area at least one triangle of
/// `against` (both index into `points`). Result: sorted indices into `query`.
std::vector<int> trianglesOverlappingAny(const std::vector<Vec2>& points, const std::vector<Face>& query,
                                         const std::vector<Face>& against);

/// All pairs (i, j), i < j, of segments (indices into `points`) that intersect
/// other than in a shared endpoint. Grid broad phase. Empty result = the
/// segments form simple (non-self-intersecting) polylines/polygons.
std::vector<std::pair<int, int>> findIntersectingSegments(const std::vector<Vec2>& points,
                                                          const std::vector<std::array<int, 2>>& segments);

}  // namespace parting
