#include "core/footprint_offset.h"

#include "core/height_field_solid.h"
#include "core/polygon_triangulation.h"

#include <polyclipping/clipper.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace parting {

namespace {

// Points in the occupied cells of a uniform grid, sorted by cell key (memory
// O(#points) whatever the cell size). Nearest-point queries search ring by
// ring: with cells at least the mean boundary edge long and the queries
// within a few cells of the boundary, a query visits a few cells of a few
// points each.
class PointGrid {
 public:
  PointGrid(const std::vector<Vec2>& points, double cell) : points_(points), cell_(cell) {
    items_.reserve(points.size());
    for (size_t i = 0; i < points.size(); ++i) items_.emplace_back(key(cellX(points[i]), cellY(points[i])), int(i));
    std::sort(items_.begin(), items_.end());
  }

  /// Index of the point nearest to q.
  int nearest(const Vec2& q) const {
    const int64_t cx = cellX(q), cy = cellY(q);
    int best = -1;
    double bestDist = std::numeric_limits<double>::infinity();
    const auto consider = [&](int i) {
      const double d = (points_[i] - q).norm();
      if (d < bestDist) bestDist = d, best = i;
    };
    // A point in ring r (cells r away) is at least (r - 1) cells from q.
    for (int64_t ring = 0; best < 0 || (ring - 1) * cell_ <= bestDist; ++ring)
      for (int64_t y = cy - ring; y <= cy + ring; ++y) {
        const bool edgeRow = y == cy - ring || y == cy + ring;
        for (int64_t x = cx - ring; x <= cx + ring; x += edgeRow || ring == 0 ? 1 : 2 * ring) visitCell(x, y, consider);
      }
    return best;
  }

  /// Calls visit(i) for every point within one cell of q's (all within `cell` of q among them).
  template <class Visit>
  void forEachNear(const Vec2& q, const Visit& visit) const {
    const int64_t cx = cellX(q), cy = cellY(q);
    for (int64_t y = cy - 1; y <= cy + 1; ++y)
      for (int64_t x = cx - 1; x <= cx + 1; ++x) visitCell(x, y, visit);
  }

 private:
  template <class Visit>
  void visitCell(int64_t x, int64_t y, const Visit& visit) const {
    auto it = std::lower_bound(items_.begin(), items_.end(), std::make_pair(key(x, y), -1));
    for (; it != items_.end() && it->first == key(x, y); ++it) visit(it->second);
  }
  int64_t cellX(const Vec2& p) const { return static_cast<int64_t>(std::floor(p.x() / cell_)); }
  int64_t cellY(const Vec2& p) const { return static_cast<int64_t>(std::floor(p.y() / cell_)); }
  // Cells stay within +-2^31 (the footprint is at most ~1e9 cells across, see the Clipper scale).
  static uint64_t key(int64_t x, int64_t y) {
    return (static_cast<uint64_t>(x) << 32) ^ (static_cast<uint64_t>(y) & 0xffffffffu);
  }

  const std::vector<Vec2>& points_;
  double cell_;
  std::vector<std::pair<uint64_t, int>> items_;
};

// Clipper works on integers: the footprint and its offset fit in +-1e9 (its
// fast range), a resolution of ~1e-9 of the size.
struct IntegerFrame {
  Vec2 origin = Vec2::Zero();
  double scale = 1.0;
  ClipperLib::IntPoint toInt(const Vec2& p) const {
    const Vec2 q = (p - origin) * scale;
    return {std::llround(q.x()), std::llround(q.y())};
  }
  Vec2 toPlane(const ClipperLib::IntPoint& q) const {
    return origin + Vec2(static_cast<double>(q.X), static_cast<double>(q.Y)) / scale;
  }
};

// The footprint's boundary loops offset outward by `clearance`: mitred
// corners (a corner's offset is a point, not an arc, so a noisy seam's every
// convex vertex adds none; the limit squares off only spikes), strictly
// simple (no two loops touching at a vertex), without the near-duplicate
// vertices rounding leaves.
ClipperLib::Paths offsetLoops(const TriMesh& surface, const std::vector<std::vector<int>>& loops,
                              const IntegerFrame& frame, double clearance) {
  ClipperLib::Paths paths;
  for (const auto& loop : loops) {
    ClipperLib::Path path;
    for (const int v : loop) path.push_back(frame.toInt(surface.V[v].head<2>()));
    paths.push_back(std::move(path));
  }
  ClipperLib::ClipperOffset offset(/*miterLimit=*/2.0);
  offset.AddPaths(paths, ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
  ClipperLib::Paths grown;
  offset.Execute(grown, clearance * frame.scale);
  ClipperLib::Clipper simplify;
  simplify.StrictlySimple(true);
  simplify.AddPaths(grown, ClipperLib::ptSubject, true);
  simplify.Execute(ClipperLib::ctUnion, grown, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  ClipperLib::CleanPolygons(grown);
  grown.erase(std::remove_if(grown.begin(), grown.end(), [](const ClipperLib::Path& p) { return p.size() < 3; }),
              grown.end());
  return grown;
}

// Heights of the offset vertices (points[first..]): the nearest boundary
// vertex's, lowered by `lift`.
std::vector<double> bandHeights(const TriMesh& surface, const std::vector<std::vector<int>>& loops,
                                const std::vector<Vec2>& points, size_t first, double clearance, double lift) {
  std::vector<Vec2> boundary;
  std::vector<int> vertex;
  double perimeter = 0.0;
  for (const auto& loop : loops)
    for (size_t i = 0; i < loop.size(); ++i) {
      boundary.push_back(points[loop[i]]);
      vertex.push_back(loop[i]);
      perimeter += (points[loop[(i + 1) % loop.size()]] - points[loop[i]]).norm();
    }
  const PointGrid grid(boundary, std::max({clearance, perimeter / boundary.size(), 1e-300}));
  std::vector<double> z;
  for (size_t i = first; i < points.size(); ++i) z.push_back(surface.V[vertex[grid.nearest(points[i])]].z() - lift);
  return z;
}

// Lowers every vertex of `out` under the balls of radius r centred on the
// surface's vertices: z <= p.z - sqrt(r^2 - d^2) for each surface vertex p at
// distance d < r in the plane. Lowering the surface by r alone keeps r only
// where it is flat: near a seam the surface is steep in its own frame (the
// seam is where it stops facing d), and a point r below it there is hardly
// farther than the seam itself.
void lowerUnderBalls(const TriMesh& surface, double r, TriMesh& out) {
  std::vector<Vec2> points;
  for (const Vec3& p : surface.V) points.push_back(p.head<2>());
  const PointGrid grid(points, r);
  for (Vec3& q : out.V)
    grid.forEachNear(q.head<2>(), [&](int i) {
      const Vec3& p = surface.V[i];
      const double d2 = (p.head<2>() - q.head<2>()).squaredNorm();
      if (d2 < r * r) q.z() = std::min(q.z(), p.z() - std::sqrt(r * r - d2));
    });
}

}  // namespace

std::optional<TriMesh> offsetFootprintSurface(const TriMesh& surface, double clearance, double lift,
                                              std::string* problem) {
  const auto fail = [&](const std::string& why) -> std::optional<TriMesh> {
    if (problem) *problem = why;
    return std::nullopt;
  };
  if (!(clearance > 0.0) || !std::isfinite(clearance)) return fail("the clearance must be positive");
  const std::vector<std::vector<int>> loops = boundaryLoops(surface);
  if (loops.empty()) return fail("its boundary loops touch at a vertex (or it has none)");

  Vec2 lo = surface.V[loops[0][0]].head<2>(), hi = lo;
  for (const auto& loop : loops)
    for (const int v : loop) lo = lo.cwiseMin(surface.V[v].head<2>()), hi = hi.cwiseMax(surface.V[v].head<2>());
  IntegerFrame frame;
  frame.origin = 0.5 * (lo + hi);
  frame.scale = 1e9 / (0.5 * (hi - lo).maxCoeff() + 4.0 * clearance);
  const ClipperLib::Paths grown = offsetLoops(surface, loops, frame, clearance);
  if (grown.empty()) return fail("the offset footprint is empty");

  // The band between the loops: points are the surface's vertices, then the
  // offset loops' (the triangulation's region is its cycles' odd nesting
  // levels: inside the offset, outside the footprint).
  const int nv = surface.numVertices();
  std::vector<Vec2> points(nv);
  for (int v = 0; v < nv; ++v) points[v] = surface.V[v].head<2>();
  std::vector<std::vector<int>> cycles = loops;
  size_t distinct = 0;
  for (const auto& loop : loops) distinct += loop.size();
  for (const ClipperLib::Path& path : grown) {
    std::vector<int> cycle;
    for (const ClipperLib::IntPoint& q : path) {
      cycle.push_back(static_cast<int>(points.size()));
      points.push_back(frame.toPlane(q));
    }
    distinct += cycle.size();
    cycles.push_back(std::move(cycle));
  }
  std::vector<Face> band;
  try {
    band = triangulateCycles(cycles, points, distinct);
  } catch (const std::exception&) {
    return fail("the offset boundary crosses the footprint's");
  }
  if (band.empty()) return fail("two boundary vertices project to the same point");

  TriMesh out;
  out.V = surface.V;
  for (Vec3& p : out.V) p.z() -= lift;
  const std::vector<double> z = bandHeights(surface, loops, points, nv, clearance, lift);
  for (size_t i = nv; i < points.size(); ++i) out.V.emplace_back(points[i].x(), points[i].y(), z[i - nv]);
  lowerUnderBalls(surface, clearance, out);
  out.F = surface.F;
  out.F.insert(out.F.end(), band.begin(), band.end());
  return out;
}

}  // namespace parting
