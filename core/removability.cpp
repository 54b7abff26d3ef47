#include "core/removability.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

namespace parting {

namespace {

// Exact predicates: a ray that passes near a triangle's edge is counted once,
// which the parity (inside or not) depends on.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangle = Kernel::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Kernel::Point_3 point(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

// A ray origin this close to a face's plane (fraction of the bbox diagonal,
// about float rounding) lies in it.
constexpr double kTouching = 1e-6;

// What a triangle of the scene belongs to: piece `id`, or the cast face owned
// by piece `id` (cast = true).
struct Owner {
  int id = -1;
  bool cast = false;
};

// What the rays of one piece met: per other piece id, or -1 for the cast.
struct PieceHits {
  std::map<int, Blocking> byPiece;
};

}  // namespace

void orderRemoval(int count, RemovabilityResult& r) {
  std::vector<char> castBlocked(count, 0);
  std::vector<std::vector<int>> blockers(count);
  for (const Blocking& b : r.blocking) {
    if (b.by < 0) castBlocked[b.piece] = 1;
    else blockers[b.piece].push_back(b.by);
  }
  std::vector<char> removed(count, 0);
  r.order.clear();
  for (bool progressed = true; progressed;) {
    progressed = false;
    for (int i = 0; i < count; ++i) {
      if (removed[i] || castBlocked[i]) continue;
      const bool free = std::all_of(blockers[i].begin(), blockers[i].end(), [&](int j) { return removed[j] != 0; });
      if (!free) continue;
      removed[i] = 1;
      r.order.push_back(i);
      progressed = true;
    }
  }
  r.stuck.clear();
  for (int i = 0; i < count; ++i)
    if (!removed[i]) r.stuck.push_back(i);
  r.removable = r.stuck.empty();
}

RemovabilityResult analyzeRemovability(const std::vector<TriMesh>& pieces, const std::vector<Vec3>& directions,
                                       const TriMesh& cast, const std::vector<int>& castOwner,
                                       const RemovabilityOptions& options, const Progress& progress) {
  RemovabilityResult r;
  r.samplesPerPiece = options.samplesPerPiece;
  const int count = static_cast<int>(pieces.size());

  // One tree over every piece's faces and the cast's.
  std::vector<Triangle> triangles;
  std::vector<Owner> owners;
  const auto addMesh = [&](const TriMesh& m, const std::function<Owner(int)>& ownerOf) {
    for (int f = 0; f < m.numFaces(); ++f) {
      const Face& t = m.F[f];
      triangles.emplace_back(point(m.V[t[0]]), point(m.V[t[1]]), point(m.V[t[2]]));
      owners.push_back(ownerOf(f));
    }
  };
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (int i = 0; i < count; ++i) {
    addMesh(pieces[i], [i](int) { return Owner{i, false}; });
    for (const Vec3& p : pieces[i].V) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  addMesh(cast, [&](int f) { return Owner{f < static_cast<int>(castOwner.size()) ? castOwner[f] : -1, true}; });
  if (triangles.empty()) {
    orderRemoval(count, r);
    return r;
  }
  const Tree tree(triangles.begin(), triangles.end());
  std::vector<Vec3> unitNormal(triangles.size()), corner(triangles.size());
  for (size_t k = 0; k < triangles.size(); ++k) {
    corner[k] = Vec3(triangles[k][0].x(), triangles[k][0].y(), triangles[k][0].z());
    const Kernel::Vector_3 n = CGAL::cross_product(triangles[k][1] - triangles[k][0], triangles[k][2] - triangles[k][0]);
    unitNormal[k] = Vec3(n.x(), n.y(), n.z()).normalized();
  }
  const double offset = options.offset * std::max(1e-300, (hi - lo).norm());
  const double touching = kTouching * (hi - lo).norm();

  std::vector<PieceHits> hits(count);
  std::atomic<int> done{0};
  tbb::parallel_for(0, count, [&](int i) {
    const Vec3 d = directions[i].normalized();
    std::vector<Primitive::Id> met;
    std::vector<int> keys;  // per hit on this ray: the other piece, or -1 for the cast (reused: no churn per ray)
    for (const Vec3& p : sampleSurface(pieces[i], options.samplesPerPiece)) {
      if (progress.cancelled()) return;
      met.clear();
      keys.clear();
      const Kernel::Ray_3 ray(point(p + offset * d), Kernel::Vector_3(d.x(), d.y(), d.z()));
      tree.all_intersected_primitives(ray, std::back_inserter(met));
      for (const Primitive::Id& id : met) {
        const size_t k = id - triangles.begin();
        const Owner& o = owners[k];
        if (o.id == i) continue;  // its own faces, and the cast under its own cavity
        // A face whose plane holds the ray's origin is slid along or touched
        // (the walls of pieces pulled the same way, carved faces two pieces
        // share), not crossed: it neither blocks nor counts for parity.
        if (std::abs(unitNormal[k].dot(p - corner[k])) < touching) continue;
        keys.push_back(o.cast ? -1 : o.id);
      }
      std::sort(keys.begin(), keys.end());
      for (size_t a = 0, e = 0; a < keys.size(); a = e) {
        const int key = keys[a];
        for (e = a; e < keys.size() && keys[e] == key; ++e) {
        }
        const size_t n = e - a;
        Blocking& b = hits[i].byPiece[key];
        if (b.samples == 0) b.where = p;
        b.piece = i, b.by = key, ++b.samples;
        // An odd count means the ray started inside that closed solid. The cast's
        // surface is not one closed solid per owner, so parity says nothing there.
        if (key >= 0 && n % 2 == 1) ++b.inside;
      }
    }
    progress.report("mold: removability", static_cast<double>(++done) / count);
  });
  progress.checkCancel();
  // A ray through an edge shared by two faces counts both: a stray odd count
  // is that, not an overlap; a real overlap puts many samples inside.
  const int overlapSamples = std::max(3, options.samplesPerPiece / 100);
  for (PieceHits& h : hits)
    for (auto& [key, b] : h.byPiece) {
      b.overlap = b.inside >= overlapSamples;
      r.blocking.push_back(b);
    }
  orderRemoval(count, r);
  return r;
}

std::vector<std::string> RemovabilityResult::explain() const {
  std::vector<std::string> lines;
  char buf[256];
  for (int i : stuck) {
    for (const Blocking& b : blocking) {
      if (b.piece != i) continue;
      const std::string by =
          b.by < 0 ? std::string("the cast (faces not ray-accessible along its direction, Sec 9.1)")
                   : "piece " + std::to_string(b.by) +
                         (b.overlap ? " (the two overlap: " + std::to_string(b.inside) + " samples inside it)" : "");
      std::snprintf(buf, sizeof buf, "piece %d is blocked by %s: %d of %d samples, e.g. at (%.4g, %.4g, %.4g)", i,
                    by.c_str(), b.samples, samplesPerPiece, b.where.x(), b.where.y(), b.where.z());
      lines.push_back(buf);
    }
  }
  return lines;
}

nlohmann::json RemovabilityResult::toJson() const {
  nlohmann::json blocks = nlohmann::json::array();
  for (const Blocking& b : blocking)
    blocks.push_back({{"piece", b.piece},
                      {"blocked_by", b.by < 0 ? nlohmann::json("cast") : nlohmann::json(b.by)},
                      {"overlap", b.overlap},
                      {"samples_inside", b.inside},
                      {"samples", b.samples},
                      {"at", {b.where.x(), b.where.y(), b.where.z()}}});
  return {{"removable", removable},
          {"order", order},
          {"stuck", stuck},
          {"blocking", blocks},
          {"samples_per_piece", samplesPerPiece},
          {"method", "rays along each piece's direction from area-weighted samples of its faces"}};
}

}  // namespace parting
