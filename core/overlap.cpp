// Exact 2D overlap predicates and their grid broad phase (see overlap.h).
//
// Predicates: only CGAL::orientation (filtered, exact on the input doubles)
// and exact coordinate comparisons decide anything, so a pair is reported the
// same way by the occlusion marking (Sec 5) and by the checker (C2).
// Broad phase: one uniform grid stored as a flat CSR array (count, prefix sum,
// fill); a pair whose boxes share several cells is tested only in the first
// common cell, so every pair is tested once.
#include "core/overlap.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace parting {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point2 = Kernel::Point_2;

/// +1 counter-clockwise, -1 clockwise, 0 collinear; exact. Two cheap exact
/// steps before CGAL's filtered predicate: coincident points (shared mesh
/// vertices, where every floating-point filter fails and CGAL would fall back
/// to multi-precision), and Shewchuk's orient2d error bound, valid without
/// underflow (tiny magnitudes go to CGAL).
int orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  if ((a.x() == b.x() && a.y() == b.y()) || (a.x() == c.x() && a.y() == c.y()) || (b.x() == c.x() && b.y() == c.y()))
    return 0;
  const double left = (a.x() - c.x()) * (b.y() - c.y()), right = (a.y() - c.y()) * (b.x() - c.x());
  const double det = left - right;
  const double sum = std::abs(left) + std::abs(right);
  constexpr double kEps = std::numeric_limits<double>::epsilon() / 2;  // 2^-53
  constexpr double kBound = (3.0 + 16.0 * kEps) * kEps;                 // Shewchuk's ccwerrboundA
  if (sum > 1e-280 && std::abs(det) > kBound * sum) return det > 0 ? 1 : -1;
  return static_cast<int>(CGAL::orientation(Point2(a.x(), a.y()), Point2(b.x(), b.y()), Point2(c.x(), c.y())));
}

/// True when the line through (p, q), whose own triangle lies on side `side`,
/// weakly separates triangle `o`: no vertex of `o` is strictly on that side.
bool edgeSeparates(const Vec2& p, const Vec2& q, int side, const Vec2* o) {
  for (int i = 0; i < 3; ++i)
    if (orient(p, q, o[i]) == side) return false;
  return true;
}

/// Separating-axis test for two non-degenerate triangles with orientations
/// sa, sb (+-1): the interiors of two convex polygons are disjoint iff a line
/// through an edge of one of them weakly separates them (closed half-planes).
bool overlapOriented(const Vec2* a, int sa, const Vec2* b, int sb) {
  for (int k = 0; k < 3; ++k)
    if (edgeSeparates(a[k], a[(k + 1) % 3], sa, b)) return false;
  for (int k = 0; k < 3; ++k)
    if (edgeSeparates(b[k], b[(k + 1) % 3], sb, a)) return false;
  return true;
}

bool samePoint(const Vec2& a, const Vec2& b) { return a.x() == b.x() && a.y() == b.y(); }

/// c lies on the closed segment [a, b], given that a, b, c are collinear.
bool withinCollinear(const Vec2& a, const Vec2& b, const Vec2& c) {
  return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= c.y() &&
         c.y() <= std::max(a.y(), b.y());
}

/// Both segments lie on one line (or are points on it): compare them as
/// intervals along an axis the line is not orthogonal to.
bool collinearSegmentsIntersect(const Vec2& p0, const Vec2& p1, const Vec2& q0, const Vec2& q1) {
  const double xs[4] = {p0.x(), p1.x(), q0.x(), q1.x()};
  const bool useX = *std::max_element(xs, xs + 4) > *std::min_element(xs, xs + 4);
  const int k = useX ? 0 : 1;
  const double lo = std::max(std::min(p0[k], p1[k]), std::min(q0[k], q1[k]));
  const double hi = std::min(std::max(p0[k], p1[k]), std::max(q0[k], q1[k]));
  if (lo < hi) return true;   // overlap of positive length
  if (lo > hi) return false;  // disjoint
  // One common point: it does not count when it is an endpoint of both.
  const Vec2* ps[2] = {&p0, &p1};
  const Vec2* qs[2] = {&q0, &q1};
  for (const Vec2* p : ps)
    for (const Vec2* q : qs)
      if ((*p)[k] == lo && samePoint(*p, *q)) return false;
  return true;
}

struct Box {
  double x0, y0, x1, y1;
};

Box triangleBox(const Vec2& a, const Vec2& b, const Vec2& c) {
  return {std::min({a.x(), b.x(), c.x()}), std::min({a.y(), b.y(), c.y()}), std::max({a.x(), b.x(), c.x()}),
          std::max({a.y(), b.y(), c.y()})};
}

/// Open boxes intersect (needed for a positive-area triangle overlap).
bool boxesOverlapOpen(const Box& a, const Box& b) {
  return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}
/// Closed boxes intersect (needed for any segment intersection).
bool boxesOverlapClosed(const Box& a, const Box& b) {
  return a.x0 <= b.x1 && b.x0 <= a.x1 && a.y0 <= b.y1 && b.y0 <= a.y1;
}

struct CellRange {
  int x0, y0, x1, y1;
  int64_t count() const { return int64_t(x1 - x0 + 1) * (y1 - y0 + 1); }
};

/// Uniform grid over a subset of boxes, as CSR: the entries of cell c are
/// entries[start[c] .. start[c+1]), in increasing box index.
class BoxGrid {
 public:
  /// Inserts boxes[i] for every i in ids (ids ascending).
  void build(const std::vector<Box>& boxes, const std::vector<int>& ids) {
    chooseCells(boxes, ids);
    ranges_.resize(boxes.size());
    start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    for (int i : ids) {
      const CellRange r = rangeOf(boxes[i]);
      ranges_[i] = r;
      for (int y = r.y0; y <= r.y1; ++y)
        for (int x = r.x0; x <= r.x1; ++x) ++start_[cell(x, y) + 1];
    }
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    entries_.resize(start_.back());
    fill_.assign(start_.begin(), start_.end() - 1);
    for (int i : ids) {
      const CellRange& r = ranges_[i];
      for (int y = r.y0; y <= r.y1; ++y)
        for (int x = r.x0; x <= r.x1; ++x) entries_[fill_[cell(x, y)]++] = i;
    }
  }

  int numCells() const { return nx_ * ny_; }
  int cell(int x, int y) const { return y * nx_ + x; }
  const Box& domain() const { return domain_; }
  const CellRange& range(int i) const { return ranges_[i]; }
  const int* begin(int c) const { return entries_.data() + start_[c]; }
  const int* end(int c) const { return entries_.data() + start_[c + 1]; }

  /// Cells covered by box b, clamped to the grid.
  CellRange rangeOf(const Box& b) const {
    return {clampX(b.x0), clampY(b.y0), clampX(b.x1), clampY(b.y1)};
  }
  /// The one cell where a pair with these cell ranges is tested.
  int firstCommonCell(const CellRange& a, const CellRange& b) const {
    return cell(std::max(a.x0, b.x0), std::max(a.y0, b.y0));
  }

 private:
  int clampX(double x) const { return clampCell((x - domain_.x0) * invCell_, nx_); }
  int clampY(double y) const { return clampCell((y - domain_.y0) * invCell_, ny_); }
  static int clampCell(double t, int n) {
    if (!(t > 0)) return 0;  // also catches NaN
    return t >= n ? n - 1 : static_cast<int>(t);
  }

  // Cell size from the mean box size (a typical box covers a few cells), then
  // grown until both the cell count and the total box-cell coverage are O(n):
  // a few huge triangles cannot blow up memory; at worst one cell remains.
  void chooseCells(const std::vector<Box>& boxes, const std::vector<int>& ids) {
    domain_ = {0, 0, 0, 0};
    double sum = 0;
    bool first = true;
    for (int i : ids) {
      const Box& b = boxes[i];
      if (first) domain_ = b, first = false;
      domain_ = {std::min(domain_.x0, b.x0), std::min(domain_.y0, b.y0), std::max(domain_.x1, b.x1),
                 std::max(domain_.y1, b.y1)};
      sum += std::max(b.x1 - b.x0, b.y1 - b.y0);
    }
    const double n = std::max<double>(1, ids.size());
    const double w = domain_.x1 - domain_.x0, h = domain_.y1 - domain_.y0;
    double size = sum / n;
    if (!(size > 0)) size = std::max(w, h) / std::sqrt(n);
    if (!(size > 0) || !std::isfinite(size)) size = 1;
    const double maxCells = 2 * n + 16, maxCoverage = 8 * n + 1024;
    for (;;) {
      const double fx = std::min(std::ceil(w / size), 1e7), fy = std::min(std::ceil(h / size), 1e7);
      nx_ = std::max(1, static_cast<int>(fx));
      ny_ = std::max(1, static_cast<int>(fy));
      invCell_ = 1.0 / size;
      if (double(nx_) * ny_ > maxCells) {
        size *= std::sqrt(double(nx_) * ny_ / maxCells) * 1.01;
        continue;
      }
      if (nx_ == 1 && ny_ == 1) break;
      double coverage = 0;
      for (int i : ids) coverage += double(rangeOf(boxes[i]).count());
      if (coverage <= maxCoverage) break;
      size *= 2;
    }
  }

  Box domain_{0, 0, 0, 0};
  double invCell_ = 1;
  int nx_ = 1, ny_ = 1;
  std::vector<CellRange> ranges_;
  std::vector<int> start_, fill_, entries_;
};

/// Per-list precomputation: box, orientation and the non-degenerate ids.
struct TriangleList {
  std::vector<Box> boxes;
  std::vector<int8_t> sign;
  std::vector<int> ids;  ///< triangles with non-zero area, ascending

  void build(const std::vector<Vec2>& points, const std::vector<Face>& tris) {
    const size_t n = tris.size();
    boxes.resize(n);
    sign.resize(n);
    ids.clear();
    for (size_t i = 0; i < n; ++i) {
      const Vec2 &a = points[tris[i][0]], &b = points[tris[i][1]], &c = points[tris[i][2]];
      sign[i] = static_cast<int8_t>(orient(a, b, c));
      boxes[i] = triangleBox(a, b, c);
      if (sign[i] != 0) ids.push_back(static_cast<int>(i));
    }
  }
};

/// Overlap of two non-degenerate triangles given by indices into `points`.
/// Shared indices (mesh neighbours, the common case in a broad phase) decide
/// cheaply and exactly: sharing an edge, they overlap iff the third vertices
/// lie on the same side of it; sharing one vertex v, iff their cones at v
/// overlap (near v each triangle is its cone), so only the four edge lines
/// through v can separate them.
bool indexedOverlap(const std::vector<Vec2>& points, const Face& ta, int sa, const Face& tb, int sb) {
  int shared = 0, ia = -1, ib = -1;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (ta[i] == tb[j]) ++shared, ia = i, ib = j;
  const Vec2 a[3] = {points[ta[0]], points[ta[1]], points[ta[2]]};
  const Vec2 b[3] = {points[tb[0]], points[tb[1]], points[tb[2]]};
  if (shared == 3) return true;  // the same triangle twice
  if (shared == 2) {
    int xa = 0, xb = 0;  // the unshared corners
    while (ta[xa] == tb[0] || ta[xa] == tb[1] || ta[xa] == tb[2]) ++xa;
    while (tb[xb] == ta[0] || tb[xb] == ta[1] || tb[xb] == ta[2]) ++xb;
    const Vec2 &u = a[(xa + 1) % 3], &w = a[(xa + 2) % 3];
    return orient(u, w, a[xa]) == orient(u, w, b[xb]);
  }
  if (shared == 1) {
    // Edges (v, next) and (prev, v) of each triangle pass through v.
    const int an = (ia + 1) % 3, ap = (ia + 2) % 3, bn = (ib + 1) % 3, bp = (ib + 2) % 3;
    auto separates = [](const Vec2& p, const Vec2& q, int side, const Vec2& x, const Vec2& y) {
      return orient(p, q, x) != side && orient(p, q, y) != side;
    };
    return !separates(a[ia], a[an], sa, b[bn], b[bp]) && !separates(a[ap], a[ia], sa, b[bn], b[bp]) &&
           !separates(b[ib], b[bn], sb, a[an], a[ap]) && !separates(b[bp], b[ib], sb, a[an], a[ap]);
  }
  return overlapOriented(a, sa, b, sb);
}

bool listOverlap(const std::vector<Vec2>& points, const std::vector<Face>& ta, const TriangleList& la, int i,
                 const std::vector<Face>& tb, const TriangleList& lb, int j) {
  return indexedOverlap(points, ta[i], la.sign[i], tb[j], lb.sign[j]);
}

/// Calls visit(i, j), i < j, for every pair sharing a cell of `grid`, once,
/// for cells [c0, c1); `boxTest` filters first.
template <class BoxTest, class Visit>
void forEachGridPair(const BoxGrid& grid, const std::vector<Box>& boxes, int c0, int c1, BoxTest boxTest,
                     Visit visit) {
  for (int c = c0; c < c1; ++c) {
    const int *b = grid.begin(c), *e = grid.end(c);
    for (const int* p = b; p != e; ++p)
      for (const int* q = p + 1; q != e; ++q) {
        if (!boxTest(boxes[*p], boxes[*q])) continue;
        if (grid.firstCommonCell(grid.range(*p), grid.range(*q)) != c) continue;
        visit(*p, *q);
      }
  }
}

}  // namespace

struct OverlapScratch::Impl {
  TriangleList a, b;
  std::vector<Box> segBoxes;
  std::vector<int> segIds;
  BoxGrid grid;
};

OverlapScratch::OverlapScratch() : impl_(std::make_unique<Impl>()) {}
OverlapScratch::~OverlapScratch() = default;
OverlapScratch::OverlapScratch(OverlapScratch&&) noexcept = default;
OverlapScratch& OverlapScratch::operator=(OverlapScratch&&) noexcept = default;

int orientation2D(const Vec2& a, const Vec2& b, const Vec2& c) { return orient(a, b, c); }

bool trianglesOverlap2D(const Vec2& a0, const Vec2& a1, const Vec2& a2, const Vec2& b0, const Vec2& b1,
                        const Vec2& b2) {
  const int sa = orient(a0, a1, a2), sb = orient(b0, b1, b2);
  if (sa == 0 || sb == 0) return false;  // a zero-area triangle overlaps nothing
  const Vec2 a[3] = {a0, a1, a2}, b[3] = {b0, b1, b2};
  return overlapOriented(a, sa, b, sb);
}

bool segmentsIntersect2D(const Vec2& p0, const Vec2& p1, const Vec2& q0, const Vec2& q1) {
  const int o1 = orient(p0, p1, q0), o2 = orient(p0, p1, q1);
  const int o3 = orient(q0, q1, p0), o4 = orient(q0, q1, p1);
  if (o1 == 0 && o2 == 0 && o3 == 0 && o4 == 0) return collinearSegmentsIntersect(p0, p1, q0, q1);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;  // proper crossing
  // Not all collinear: the lines meet in at most one point, which is an
  // endpoint lying on the other segment. It counts unless it is shared.
  const bool shared = samePoint(p0, q0) || samePoint(p0, q1) || samePoint(p1, q0) || samePoint(p1, q1);
  if (shared) return false;
  return (o1 == 0 && withinCollinear(p0, p1, q0)) || (o2 == 0 && withinCollinear(p0, p1, q1)) ||
         (o3 == 0 && withinCollinear(q0, q1, p0)) || (o4 == 0 && withinCollinear(q0, q1, p1));
}

void findOverlappingTriangles(const std::vector<Vec2>& points, const std::vector<Face>& tris,
                              OverlapScratch& scratch, std::vector<std::pair<int, int>>& pairs) {
  OverlapScratch::Impl& s = scratch.impl();
  pairs.clear();
  s.a.build(points, tris);
  s.grid.build(s.a.boxes, s.a.ids);
  forEachGridPair(s.grid, s.a.boxes, 0, s.grid.numCells(), boxesOverlapOpen, [&](int i, int j) {
    ++scratch.exactTests;
    if (listOverlap(points, tris, s.a, i, tris, s.a, j)) pairs.emplace_back(i, j);
  });
  std::sort(pairs.begin(), pairs.end());
}

std::vector<std::pair<int, int>> findOverlappingTriangles(const std::vector<Vec2>& points,
                                                          const std::vector<Face>& tris) {
  OverlapScratch scratch;
  std::vector<std::pair<int, int>> pairs;
  if (tris.size() < 20000) {
    findOverlappingTriangles(points, tris, scratch, pairs);
    return pairs;
  }
  // Large inputs (the checker): cells in parallel; sorting makes the result
  // independent of the thread count. Isolated so that a caller's own
  // thread-local state is never re-entered by a stolen outer task.
  OverlapScratch::Impl& s = scratch.impl();
  s.a.build(points, tris);
  s.grid.build(s.a.boxes, s.a.ids);
  tbb::enumerable_thread_specific<std::vector<std::pair<int, int>>> local;
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, s.grid.numCells(), 64), [&](const tbb::blocked_range<int>& r) {
      auto& out = local.local();
      forEachGridPair(s.grid, s.a.boxes, r.begin(), r.end(), boxesOverlapOpen, [&](int i, int j) {
        if (listOverlap(points, tris, s.a, i, tris, s.a, j)) out.emplace_back(i, j);
      });
    });
  });
  for (const auto& part : local) pairs.insert(pairs.end(), part.begin(), part.end());
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

namespace {

/// Shared driver of markOverlappingTriangles / trianglesOverlappingAny: query
/// triangles are looked up in a grid over `against`. With `firstHitOnly`, a
/// query stops at its first overlap and `againstHit` is not complete.
void queryAgainst(const std::vector<Vec2>& points, const std::vector<Face>& query, const std::vector<Face>& against,
                  OverlapScratch::Impl& s, bool firstHitOnly, std::vector<char>& queryHit,
                  std::vector<char>& againstHit, int64_t& tests) {
  const BoxGrid& grid = s.grid;
  for (int q : s.a.ids) {
    const Box& qb = s.a.boxes[q];
    if (!boxesOverlapOpen(qb, grid.domain())) continue;
    const CellRange qr = grid.rangeOf(qb);
    for (int y = qr.y0; y <= qr.y1; ++y)
      for (int x = qr.x0; x <= qr.x1; ++x) {
        const int c = grid.cell(x, y);
        for (const int* p = grid.begin(c); p != grid.end(c); ++p) {
          const int j = *p;
          if (queryHit[q] && (firstHitOnly || againstHit[j])) continue;
          if (!boxesOverlapOpen(qb, s.b.boxes[j]) || grid.firstCommonCell(qr, grid.range(j)) != c) continue;
          ++tests;
          if (listOverlap(points, query, s.a, q, against, s.b, j)) queryHit[q] = againstHit[j] = 1;
        }
      }
  }
}

}  // namespace

void markOverlappingTriangles(const std::vector<Vec2>& points, const std::vector<Face>& query,
                              const std::vector<Face>& against, bool withinAgainst, OverlapScratch& scratch,
                              std::vector<char>& queryHit, std::vector<char>& againstHit) {
  OverlapScratch::Impl& s = scratch.impl();
  queryHit.assign(query.size(), 0);
  againstHit.assign(against.size(), 0);
  s.b.build(points, against);
  if (s.b.ids.empty()) return;
  s.grid.build(s.b.boxes, s.b.ids);
  if (withinAgainst)
    forEachGridPair(s.grid, s.b.boxes, 0, s.grid.numCells(), boxesOverlapOpen, [&](int i, int j) {
      if (againstHit[i] && againstHit[j]) return;
      ++scratch.exactTests;
      if (listOverlap(points, against, s.b, i, against, s.b, j)) againstHit[i] = againstHit[j] = 1;
    });
  s.a.build(points, query);
  queryAgainst(points, query, against, s, false, queryHit, againstHit, scratch.exactTests);
}

std::vector<int> trianglesOverlappingAny(const std::vector<Vec2>& points, const std::vector<Face>& query,
                                         const std::vector<Face>& against) {
  OverlapScratch scratch;
  OverlapScratch::Impl& s = scratch.impl();
  std::vector<char> queryHit(query.size(), 0), againstHit(against.size(), 0);
  s.b.build(points, against);
  std::vector<int> result;
  if (s.b.ids.empty()) return result;
  s.grid.build(s.b.boxes, s.b.ids);
  s.a.build(points, query);
  queryAgainst(points, query, against, s, true, queryHit, againstHit, scratch.exactTests);
  for (size_t i = 0; i < query.size(); ++i)
    if (queryHit[i]) result.push_back(static_cast<int>(i));
  return result;
}

void findIntersectingSegments(const std::vector<Vec2>& points, const std::vector<std::array<int, 2>>& segments,
                              OverlapScratch& scratch, std::vector<std::pair<int, int>>& pairs) {
  OverlapScratch::Impl& s = scratch.impl();
  pairs.clear();
  const size_t n = segments.size();
  s.segBoxes.resize(n);
  s.segIds.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec2 &a = points[segments[i][0]], &b = points[segments[i][1]];
    s.segBoxes[i] = {std::min(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.x(), b.x()), std::max(a.y(), b.y())};
    s.segIds[i] = static_cast<int>(i);
  }
  s.grid.build(s.segBoxes, s.segIds);
  forEachGridPair(s.grid, s.segBoxes, 0, s.grid.numCells(), boxesOverlapClosed, [&](int i, int j) {
    const auto &si = segments[i], &sj = segments[j];
    ++scratch.exactTests;
    if (segmentsIntersect2D(points[si[0]], points[si[1]], points[sj[0]], points[sj[1]])) pairs.emplace_back(i, j);
  });
  std::sort(pairs.begin(), pairs.end());
}

std::vector<std::pair<int, int>> findIntersectingSegments(const std::vector<Vec2>& points,
                                                          const std::vector<std::array<int, 2>>& segments) {
  OverlapScratch scratch;
  std::vector<std::pair<int, int>> pairs;
  findIntersectingSegments(points, segments, scratch, pairs);
  return pairs;
}

namespace {

/// The closed segment (s0, s1) meets the open interior of the non-degenerate
/// triangle t with orientation `sign`. Separating axes of a triangle and a
/// segment: the triangle's edge lines and the segment's own line.
bool segmentMeetsOpenTriangle(const Vec2& s0, const Vec2& s1, const Vec2* t, int sign) {
  for (int k = 0; k < 3; ++k) {
    const Vec2 &a = t[k], &b = t[(k + 1) % 3];
    if (orient(a, b, s0) != sign && orient(a, b, s1) != sign) return false;
  }
  if (samePoint(s0, s1)) return true;  // a point strictly inside every edge
  const int o0 = orient(s0, s1, t[0]), o1 = orient(s0, s1, t[1]), o2 = orient(s0, s1, t[2]);
  const bool allLeft = o0 >= 0 && o1 >= 0 && o2 >= 0, allRight = o0 <= 0 && o1 <= 0 && o2 <= 0;
  return !allLeft && !allRight;
}

}  // namespace

struct SegmentQuery::Impl {
  const std::vector<Vec2>* points = nullptr;
  const std::vector<std::array<int, 2>>* segments = nullptr;
  std::vector<Box> boxes;
  std::vector<int> ids;
  BoxGrid grid;
};

SegmentQuery::SegmentQuery() : impl_(std::make_unique<Impl>()) {}
SegmentQuery::~SegmentQuery() = default;
SegmentQuery::SegmentQuery(SegmentQuery&&) noexcept = default;
SegmentQuery& SegmentQuery::operator=(SegmentQuery&&) noexcept = default;

void SegmentQuery::build(const std::vector<Vec2>& points, const std::vector<std::array<int, 2>>& segments) {
  Impl& s = *impl_;
  s.points = &points;
  s.segments = &segments;
  const size_t n = segments.size();
  s.boxes.resize(n);
  s.ids.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec2 &a = points[segments[i][0]], &b = points[segments[i][1]];
    s.boxes[i] = {std::min(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.x(), b.x()), std::max(a.y(), b.y())};
    s.ids[i] = static_cast<int>(i);
  }
  s.grid.build(s.boxes, s.ids);
}

int SegmentQuery::windingNumber(const Vec2& p) const {
  const Impl& s = *impl_;
  if (s.ids.empty()) return 0;
  const BoxGrid& grid = s.grid;
  // Crossings of the ray from p towards +x (Sunday's half-open rule, exact).
  // A crossing segment has its box in p's cell row at or right of p's cell;
  // it is counted in the first such cell of its range only.
  const CellRange pr = grid.rangeOf({p.x(), p.y(), p.x(), p.y()});
  const int width = grid.rangeOf(grid.domain()).x1;
  int winding = 0;
  for (int x = pr.x0; x <= width; ++x) {
    const int c = grid.cell(x, pr.y0);
    for (const int* it = grid.begin(c); it != grid.end(c); ++it) {
      const int i = *it;
      if (std::max(grid.range(i).x0, pr.x0) != x) continue;
      const Vec2 &a = (*s.points)[(*s.segments)[i][0]], &b = (*s.points)[(*s.segments)[i][1]];
      if (a.y() <= p.y()) {
        if (b.y() > p.y() && orient(a, b, p) > 0) ++winding;
      } else if (b.y() <= p.y() && orient(a, b, p) < 0) {
        --winding;
      }
    }
  }
  return winding;
}

struct TriangleQuery::Impl {
  const std::vector<Vec2>* points = nullptr;
  const std::vector<Face>* tris = nullptr;
  TriangleList list;
  BoxGrid grid;
  mutable int64_t tests = 0;
};

TriangleQuery::TriangleQuery() : impl_(std::make_unique<Impl>()) {}
TriangleQuery::~TriangleQuery() = default;
TriangleQuery::TriangleQuery(TriangleQuery&&) noexcept = default;
TriangleQuery& TriangleQuery::operator=(TriangleQuery&&) noexcept = default;

void TriangleQuery::build(const std::vector<Vec2>& points, const std::vector<Face>& tris) {
  Impl& s = *impl_;
  s.points = &points;
  s.tris = &tris;
  s.list.build(points, tris);
  s.grid.build(s.list.boxes, s.list.ids);
}

int TriangleQuery::sign(int i) const { return impl_->list.sign[i]; }

void TriangleQuery::candidates(const Vec2& lo, const Vec2& hi, std::vector<int>& out) const {
  const Impl& s = *impl_;
  if (s.list.ids.empty()) return;
  const Box q{lo.x(), lo.y(), hi.x(), hi.y()};
  if (!boxesOverlapClosed(q, s.grid.domain())) return;
  const CellRange qr = s.grid.rangeOf(q);
  for (int y = qr.y0; y <= qr.y1; ++y)
    for (int x = qr.x0; x <= qr.x1; ++x) {
      const int c = s.grid.cell(x, y);
      for (const int* it = s.grid.begin(c); it != s.grid.end(c); ++it)
        if (boxesOverlapClosed(q, s.list.boxes[*it]) && s.grid.firstCommonCell(qr, s.grid.range(*it)) == c)
          out.push_back(*it);
    }
}

int TriangleQuery::firstOverlap(const Face& t, int tSign, int exclude) const {
  const Impl& s = *impl_;
  if (s.list.ids.empty()) return -1;
  const std::vector<Vec2>& P = *s.points;
  const Box q = triangleBox(P[t[0]], P[t[1]], P[t[2]]);
  if (!boxesOverlapClosed(q, s.grid.domain())) return -1;
  const CellRange qr = s.grid.rangeOf(q);
  const bool oneCell = qr.count() == 1;
  for (int y = qr.y0; y <= qr.y1; ++y)
    for (int x = qr.x0; x <= qr.x1; ++x) {
      const int c = s.grid.cell(x, y);
      for (const int* it = s.grid.begin(c); it != s.grid.end(c); ++it) {
        const int j = *it;
        if (j == exclude || !boxesOverlapClosed(q, s.list.boxes[j])) continue;
        if (!oneCell && s.grid.firstCommonCell(qr, s.grid.range(j)) != c) continue;  // tested in another cell
        ++s.tests;
        if (indexedOverlap(P, t, tSign, (*s.tris)[j], s.list.sign[j])) return j;
      }
    }
  return -1;
}

int64_t TriangleQuery::exactTests() const { return impl_->tests; }

namespace {

/// Cheap exact rejection before the contact tests: the triangle lies in one
/// closed half-plane of the segment's line and touches the line at most in
/// one vertex that is an endpoint of the segment (a mesh neighbour sharing
/// it, the common case). Then the segment meets neither its interior nor an
/// edge other than in that shared endpoint.
bool segmentMissesTriangle(const Vec2& s0, const Vec2& s1, const Vec2* t) {
  int positive = 0, negative = 0, shared = 0;
  for (int k = 0; k < 3; ++k) {
    const int o = orient(s0, s1, t[k]);
    if (o > 0) {
      ++positive;
    } else if (o < 0) {
      ++negative;
    } else if (samePoint(t[k], s0) || samePoint(t[k], s1)) {
      ++shared;
    } else {
      return false;  // a vertex on the line elsewhere: leave it to the full tests
    }
  }
  return shared <= 1 && (positive == 0 || negative == 0);
}

}  // namespace

uint8_t segmentTriangleContact(const Vec2& s0, const Vec2& s1, const Vec2* t, int sign) {
  if (segmentMissesTriangle(s0, s1, t)) return 0;
  uint8_t bits = 0;
  if (sign != 0 && segmentMeetsOpenTriangle(s0, s1, t, sign)) bits |= kContactInterior;
  for (int k = 0; k < 3; ++k)
    if (segmentsIntersect2D(t[k], t[(k + 1) % 3], s0, s1)) bits |= static_cast<uint8_t>(kContactEdge0 << k);
  return bits;
}

}  // namespace parting
