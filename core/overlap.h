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
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace parting {

/// Exact orientation of (a, b, c): +1 counter-clockwise, -1 clockwise, 0 collinear.
int orientation2D(const Vec2& a, const Vec2& b, const Vec2& c);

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

/// Reusable buffers of the grid broad phase, so that repeated queries (one per
/// candidate set and thread, core/occlusion.h) allocate nothing once warm.
/// One per thread: not safe to share between concurrent calls.
class OverlapScratch {
 public:
  OverlapScratch();
  ~OverlapScratch();
  OverlapScratch(const OverlapScratch&) = delete;
  OverlapScratch& operator=(const OverlapScratch&) = delete;
  OverlapScratch(OverlapScratch&&) noexcept;
  OverlapScratch& operator=(OverlapScratch&&) noexcept;

  struct Impl;
  Impl& impl() { return *impl_; }

  int64_t exactTests = 0;  ///< statistics: exact pair tests run with this scratch so far


 private:
  std::unique_ptr<Impl> impl_;
};

/// As findOverlappingTriangles, single-threaded, into `pairs` (cleared first, sorted).
void findOverlappingTriangles(const std::vector<Vec2>& points, const std::vector<Face>& tris,
                              OverlapScratch& scratch, std::vector<std::pair<int, int>>& pairs);

/// Marks both triangles of every positive-area overlapping pair (query[i], against[j]),
/// and, when `withinAgainst`, of every overlapping pair inside `against`. `queryHit`
/// and `againstHit` are resized to the list sizes and hold 1 for marked triangles.
/// Single-threaded; both lists index into `points`.
void markOverlappingTriangles(const std::vector<Vec2>& points, const std::vector<Face>& query,
                              const std::vector<Face>& against, bool withinAgainst, OverlapScratch& scratch,
                              std::vector<char>& queryHit, std::vector<char>& againstHit);

/// As findIntersectingSegments, single-threaded, into `pairs` (cleared first, sorted).
void findIntersectingSegments(const std::vector<Vec2>& points, const std::vector<std::array<int, 2>>& segments,
                              OverlapScratch& scratch, std::vector<std::pair<int, int>>& pairs);

/// Directed segments prepared for repeated exact queries against them; in
/// core/occlusion.h: the projected boundary of a candidate set. Reusable:
/// build() replaces the contents and keeps the buffers.
class SegmentQuery {
 public:
  SegmentQuery();
  ~SegmentQuery();
  SegmentQuery(SegmentQuery&&) noexcept;
  SegmentQuery& operator=(SegmentQuery&&) noexcept;

  /// Indexes `segments` (tail, head) into `points`; both are used by reference
  /// until the next build.
  void build(const std::vector<Vec2>& points, const std::vector<std::array<int, 2>>& segments);
  /// Exact winding number around p of the segments read as a closed 1-chain
  /// (e.g. the boundary of a surface patch). p must lie on no segment.
  int windingNumber(const Vec2& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Triangles prepared for many box queries and exact overlap tests: in
/// core/occlusion.h, all faces of a candidate set, probed by the few faces
/// and boundary segments that need exact tests (uniform grid, flat CSR).
/// Reusable: build() replaces the contents and keeps the buffers.
class TriangleQuery {
 public:
  TriangleQuery();
  ~TriangleQuery();
  TriangleQuery(TriangleQuery&&) noexcept;
  TriangleQuery& operator=(TriangleQuery&&) noexcept;

  /// Indexes `tris` (into `points`; both used by reference until the next build).
  void build(const std::vector<Vec2>& points, const std::vector<Face>& tris);
  /// Exact orientation of indexed triangle i (0: zero area, never a candidate).
  int sign(int i) const;
  /// Appends the indexed non-degenerate triangles whose closed boxes meet the closed box [lo, hi].
  void candidates(const Vec2& lo, const Vec2& hi, std::vector<int>& out) const;
  /// An indexed triangle other than `exclude` that overlaps triangle t
  /// (orientation tSign != 0) with positive area, or -1; exact, with the
  /// index-sharing shortcuts (shared edge or vertex). Stops at the first one
  /// found: for "does t overlap anything", far cheaper than testing every
  /// candidate where many boxes pile up (folds seen edge-on).
  int firstOverlap(const Face& t, int tSign, int exclude = -1) const;
  /// Statistics: exact pair tests run since construction.
  int64_t exactTests() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Bits of segmentTriangleContact().
enum SegmentContact : uint8_t { kContactInterior = 1, kContactEdge0 = 2, kContactEdge1 = 4, kContactEdge2 = 8 };

/// Exact: how the closed segment (s0, s1) meets triangle t, whose exact
/// orientation is `sign`: kContactInterior when it meets the open interior
/// (never for sign 0), kContactEdge0 << k when it meets edge (t[k], t[k+1])
/// other than in a shared endpoint.
uint8_t segmentTriangleContact(const Vec2& s0, const Vec2& s1, const Vec2* t, int sign);

}  // namespace parting
