#include "core/footprint_offset.h"

#include "core/height_field_solid.h"
#include "core/polygon_triangulation.h"

#include <polyclipping/clipper.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace parting {

namespace {

// Nearest-point queries on the boundary vertices: a uniform grid, searched
// ring by ring (expected O(1) per query for points near the boundary).
class NearestVertex {
 public:
  NearestVertex(const std::vector<Vec2>& points, double cell) : points_(points), cell_(cell) {
    lo_ = hi_ = points.front();
    for (const Vec2& p : points) lo_ = lo_.cwiseMin(p), hi_ = hi_.cwiseMax(p);
    nx_ = std::max(1, static_cast<int>((hi_.x() - lo_.x()) / cell_) + 1);
    ny_ = std::max(1, static_cast<int>((hi_.y() - lo_.y()) / cell_) + 1);
    start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    for (const Vec2& p : points) ++start_[cellOf(p) + 1];
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    items_.resize(points.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < points.size(); ++i) items_[fill[cellOf(points[i])]++] = static_cast<int>(i);
  }

  /// Index of the point nearest to q.
  int operator()(const Vec2& q) const {
    const int cx = std::clamp(static_cast<int>((q.x() - lo_.x()) / cell_), 0, nx_ - 1);
    const int cy = std::clamp(static_cast<int>((q.y() - lo_.y()) / cell_), 0, ny_ - 1);
    int best = -1;
    double bestDist = std::numeric_limits<double>::infinity();
    for (int ring = 0; ring <= std::max(nx_, ny_); ++ring) {
      // A point in ring r is at least (r - 1) cells from q.
      if (best >= 0 && (ring - 1) * cell_ > bestDist) break;
      for (int y = cy - ring; y <= cy + ring; ++y)
        for (int x = cx - ring; x <= cx + ring; ++x) {
          if (x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
          if (std::max(std::abs(x - cx), std::abs(y - cy)) != ring) continue;  // the ring's cells only
          const size_t c = static_cast<size_t>(y) * nx_ + x;
          for (int k = start_[c]; k < start_[c + 1]; ++k) {
            const double d = (points_[items_[k]] - q).norm();
            if (d < bestDist) bestDist = d, best = items_[k];
          }
        }
    }
    return best;
  }

 private:
  size_t cellOf(const Vec2& p) const {
    const int x = std::clamp(static_cast<int>((p.x() - lo_.x()) / cell_), 0, nx_ - 1);
    const int y = std::clamp(static_cast<int>((p.y() - lo_.y()) / cell_), 0, ny_ - 1);
    return static_cast<size_t>(y) * nx_ + x;
  }

  const std::vector<Vec2>& points_;
  double cell_;
  Vec2 lo_, hi_;
  int nx_ = 1, ny_ = 1;
  std::vector<int> start_, items_;
};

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

  // Clipper works on integers: the footprint and its offset fit in +-1e9 (its
  // fast range), a resolution of ~1e-9 of the size.
  Vec2 lo = surface.V[loops[0][0]].head<2>(), hi = lo;
  for (const auto& loop : loops)
    for (const int v : loop) lo = lo.cwiseMin(surface.V[v].head<2>()), hi = hi.cwiseMax(surface.V[v].head<2>());
  const Vec2 origin = 0.5 * (lo + hi);
  const double scale = 1e9 / (0.5 * (hi - lo).maxCoeff() + 4.0 * clearance);
  ClipperLib::Paths paths;
  for (const auto& loop : loops) {
    ClipperLib::Path path;
    for (const int v : loop) {
      const Vec2 p = (surface.V[v].head<2>() - origin) * scale;
      path.emplace_back(std::llround(p.x()), std::llround(p.y()));
    }
    paths.push_back(std::move(path));
  }
  // Mitred joins (a corner's offset is a point, not an arc: no new vertices
  // on a noisy seam's every convex vertex); the limit squares off only spikes.
  ClipperLib::ClipperOffset offset(/*miterLimit=*/2.0);
  offset.AddPaths(paths, ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
  ClipperLib::Paths grown;
  offset.Execute(grown, clearance * scale);
  // Strictly simple loops (no two touching at a vertex), without the
  // near-duplicate vertices rounding leaves.
  ClipperLib::Clipper simplify;
  simplify.StrictlySimple(true);
  simplify.AddPaths(grown, ClipperLib::ptSubject, true);
  simplify.Execute(ClipperLib::ctUnion, grown, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  ClipperLib::CleanPolygons(grown);
  grown.erase(std::remove_if(grown.begin(), grown.end(), [](const ClipperLib::Path& p) { return p.size() < 3; }),
              grown.end());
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
      points.push_back(origin + Vec2(static_cast<double>(q.X), static_cast<double>(q.Y)) / scale);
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
  std::vector<Vec2> boundary;
  std::vector<int> boundaryVertex;
  for (const auto& loop : loops)
    for (const int v : loop) boundary.push_back(points[v]), boundaryVertex.push_back(v);
  // About one boundary vertex per cell, but no finer than the clearance (the
  // offset vertices lie about that far out).
  const double cell = std::max({clearance, (hi - lo).maxCoeff() / std::sqrt(double(boundary.size())), 1e-300});
  const NearestVertex nearest(boundary, cell);
  for (size_t i = nv; i < points.size(); ++i)
    out.V.emplace_back(points[i].x(), points[i].y(), surface.V[boundaryVertex[nearest(points[i])]].z() - lift);
  out.F = surface.F;
  out.F.insert(out.F.end(), band.begin(), band.end());
  return out;
}

}  // namespace parting
