#include "core/picking.h"

#include <algorithm>
#include <cmath>
#include <functional>

namespace parting {
namespace {

constexpr int kLeafSize = 4;

/// Slab test; returns the entry distance or +inf when the box is missed.
double rayBox(const Vec3& origin, const Vec3& inverse, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
              double tMax) {
  double t0 = 0.0, t1 = tMax;
  for (int a = 0; a < 3; ++a) {
    double n = (lo[a] - origin[a]) * inverse[a], f = (hi[a] - origin[a]) * inverse[a];
    if (n > f) std::swap(n, f);
    t0 = std::max(t0, n);
    t1 = std::min(t1, f);
    if (t0 > t1) return HUGE_VAL;
  }
  return t0;
}

/// Moller-Trumbore; both sides of the face count (the brush paints what it sees).
bool rayTriangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c, double* t, double* u,
                 double* v) {
  const Vec3 e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return false;
  const double inv = 1.0 / det;
  const Vec3 s = o - a;
  *u = s.dot(p) * inv;
  if (*u < 0.0 || *u > 1.0) return false;
  const Vec3 q = s.cross(e1);
  *v = d.dot(q) * inv;
  if (*v < 0.0 || *u + *v > 1.0) return false;
  *t = e2.dot(q) * inv;
  return *t > 0.0;
}

}  // namespace

MeshBvh::MeshBvh(const TriMesh& mesh) : mesh_(&mesh) {
  const int n = mesh.numFaces();
  order_.resize(n);
  std::vector<Vec3> centroids(n);
  for (int f = 0; f < n; ++f) {
    order_[f] = f;
    centroids[f] = (mesh.V[mesh.F[f][0]] + mesh.V[mesh.F[f][1]] + mesh.V[mesh.F[f][2]]) / 3.0;
  }
  nodes_.reserve(n > 0 ? 2 * (n / kLeafSize + 1) : 1);
  if (n > 0) build(0, n, centroids);
}

int MeshBvh::build(int begin, int end, std::vector<Vec3>& centroids) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(HUGE_VAL), hi = -lo, clo = lo, chi = -lo;
  for (int i = begin; i < end; ++i) {
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = mesh_->V[mesh_->F[order_[i]][k]];
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
    clo = clo.cwiseMin(centroids[order_[i]]), chi = chi.cwiseMax(centroids[order_[i]]);
  }
  nodes_[index].lo = lo;
  nodes_[index].hi = hi;
  if (end - begin <= kLeafSize) {
    nodes_[index].first = begin;
    nodes_[index].count = end - begin;
    return index;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return centroids[a][axis] < centroids[b][axis]; });
  build(begin, mid, centroids);
  const int right = build(mid, end, centroids);
  nodes_[index].first = right;
  nodes_[index].count = 0;
  return index;
}

std::optional<RayHit> MeshBvh::raycast(const Vec3& origin, const Vec3& direction, double tMax) const {
  if (nodes_.empty()) return std::nullopt;
  const Vec3 inverse(1.0 / direction.x(), 1.0 / direction.y(), 1.0 / direction.z());
  std::optional<RayHit> best;
  double bestT = tMax;
  int stack[128];  // depth of a median split tree is log2(#F / 4) + 1, far below 128
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (rayBox(origin, inverse, node.lo, node.hi, bestT) == HUGE_VAL) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const Face& f = mesh_->F[order_[i]];
        double t, u, v;
        if (rayTriangle(origin, direction, mesh_->V[f[0]], mesh_->V[f[1]], mesh_->V[f[2]], &t, &u, &v) &&
            t <= bestT) {
          bestT = t;
          best = RayHit{order_[i], t, origin + t * direction, Vec3(1.0 - u - v, u, v)};
        }
      }
      continue;
    }
    // Visit the nearer child first so the far one is usually culled by bestT.
    const int left = static_cast<int>(&node - nodes_.data()) + 1, right = node.first;
    const double tl = rayBox(origin, inverse, nodes_[left].lo, nodes_[left].hi, bestT);
    const double tr = rayBox(origin, inverse, nodes_[right].lo, nodes_[right].hi, bestT);
    if (tl <= tr) {
      if (tr != HUGE_VAL) stack[top++] = right;
      if (tl != HUGE_VAL) stack[top++] = left;
    } else {
      if (tl != HUGE_VAL) stack[top++] = left;
      stack[top++] = right;
    }
  }
  return best;
}

BrushFill::BrushFill(const TriMesh& mesh, const MeshTopology& topology)
    : topology_(&topology), centroids_(mesh.F.size()), distance_(mesh.F.size(), 0.0), stamp_(mesh.F.size(), 0) {
  for (size_t f = 0; f < mesh.F.size(); ++f) {
    centroids_[f] = (mesh.V[mesh.F[f][0]] + mesh.V[mesh.F[f][1]] + mesh.V[mesh.F[f][2]]) / 3.0;
  }
}

const std::vector<int>& BrushFill::facesWithin(int seedFace, const Vec3& center, double radius) {
  result_.clear();
  if (seedFace < 0 || seedFace >= static_cast<int>(centroids_.size())) return result_;
  if (++currentStamp_ == 0) {  // wrapped: reset the stamps once every 2^32 strokes
    std::fill(stamp_.begin(), stamp_.end(), 0);
    currentStamp_ = 1;
  }
  // Dijkstra over face centroids; stamp_ marks faces seen in this query,
  // distance_ holds their tentative distance. Settled faces are re-pushed at
  // most once per improvement (lazy deletion).
  const auto greater = std::greater<std::pair<double, int>>();
  heap_.clear();
  const double d0 = (centroids_[seedFace] - center).norm();
  stamp_[seedFace] = currentStamp_;
  distance_[seedFace] = d0;
  heap_.push_back({d0, seedFace});
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), greater);
    const auto [d, f] = heap_.back();
    heap_.pop_back();
    if (d > distance_[f]) continue;  // stale entry
    result_.push_back(f);
    for (int k = 0; k < 3; ++k) {
      const int g = topology_->faceNeighbors[f][k];
      if (g < 0) continue;
      const double dg = d + (centroids_[g] - centroids_[f]).norm();
      if (dg > kPathSlack * radius || (centroids_[g] - center).norm() > radius) continue;
      if (stamp_[g] != currentStamp_ || dg < distance_[g]) {
        stamp_[g] = currentStamp_;
        distance_[g] = dg;
        heap_.push_back({dg, g});
        std::push_heap(heap_.begin(), heap_.end(), greater);
      }
    }
  }
  return result_;
}

}  // namespace parting
