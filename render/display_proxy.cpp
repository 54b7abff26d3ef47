#include "render/display_proxy.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

namespace parting {
namespace {

/// Per vertex its cluster (grid cell) and the cluster count.
struct Clustering {
  std::vector<int> cluster;
  int count = 0;
};

Clustering clusterVertices(const TriMesh& mesh, const Vec3& lo, double cell) {
  constexpr int64_t kCells = int64_t(1) << 21;  // per axis: three indices in one 64-bit key
  Clustering c;
  c.cluster.resize(mesh.V.size());
  std::unordered_map<uint64_t, int> ids;
  ids.reserve(mesh.V.size() / 2);
  for (size_t v = 0; v < mesh.V.size(); ++v) {
    uint64_t key = 0;
    for (int i = 0; i < 3; ++i) {
      const double t = std::floor((mesh.V[v][i] - lo[i]) / cell);
      const int64_t index = std::clamp<int64_t>(std::isfinite(t) ? static_cast<int64_t>(t) : 0, 0, kCells - 1);
      key |= static_cast<uint64_t>(index) << (21 * i);
    }
    c.cluster[v] = ids.try_emplace(key, c.count).first->second;
    if (c.cluster[v] == c.count) ++c.count;
  }
  return c;
}

struct TripleHash {
  size_t operator()(const std::array<int, 3>& t) const {
    uint64_t h = 1469598103934665603ull;
    for (int x : t) h = (h ^ static_cast<uint32_t>(x)) * 1099511628211ull;
    return static_cast<size_t>(h);
  }
};

/// Faces with three distinct clusters and some area, each kept once (two
/// faces folded onto the same cluster triple would only fight in the depth
/// buffer; slivers far below a cell's area cover no pixel).
void collectFaces(const TriMesh& mesh, const Clustering& c, double minArea, DisplayProxy& proxy) {
  std::unordered_set<std::array<int, 3>, TripleHash> seen;
  seen.reserve(mesh.F.size() / 4);
  for (size_t f = 0; f < mesh.F.size(); ++f) {
    const Face& t = mesh.F[f];
    const Face q{c.cluster[t[0]], c.cluster[t[1]], c.cluster[t[2]]};
    if (q[0] == q[1] || q[1] == q[2] || q[0] == q[2]) continue;
    std::array<int, 3> key{q[0], q[1], q[2]};
    std::sort(key.begin(), key.end());
    const Vec3& a = proxy.mesh.V[q[0]];
    if (0.5 * (proxy.mesh.V[q[1]] - a).cross(proxy.mesh.V[q[2]] - a).norm() < minArea) continue;
    if (!seen.insert(key).second) continue;
    proxy.mesh.F.push_back(q);
    proxy.sourceFace.push_back(static_cast<int>(f));
  }
}

DisplayProxy clusteredProxy(const TriMesh& mesh, const Clustering& c, double cell) {
  DisplayProxy proxy;
  std::vector<Vec3> sum(c.count, Vec3::Zero());
  std::vector<int> members(c.count, 0);
  proxy.sourceVertex.assign(c.count, -1);
  for (size_t v = 0; v < mesh.V.size(); ++v) {
    const int k = c.cluster[v];
    sum[k] += mesh.V[v];
    ++members[k];
    if (proxy.sourceVertex[k] < 0) proxy.sourceVertex[k] = static_cast<int>(v);
  }
  proxy.mesh.V.resize(c.count);
  for (int k = 0; k < c.count; ++k) proxy.mesh.V[k] = sum[k] / std::max(members[k], 1);
  collectFaces(mesh, c, 1e-4 * cell * cell, proxy);
  return proxy;
}

DisplayProxy identityProxy(const TriMesh& mesh) {
  DisplayProxy proxy;
  proxy.mesh = mesh;
  proxy.sourceFace.resize(mesh.F.size());
  std::iota(proxy.sourceFace.begin(), proxy.sourceFace.end(), 0);
  proxy.sourceVertex.resize(mesh.V.size());
  std::iota(proxy.sourceVertex.begin(), proxy.sourceVertex.end(), 0);
  return proxy;
}

}  // namespace

DisplayProxy makeDisplayProxy(const TriMesh& mesh, const DisplayProxyOptions& options) {
  const int target = std::max(options.targetFaces, 16);
  if (mesh.numFaces() <= target) return identityProxy(mesh);
  double area = 0.0;
  for (int f = 0; f < mesh.numFaces(); ++f) area += faceArea(mesh, f);
  const std::array<Vec3, 2> box = boundingBox(mesh);
  const double diagonal = std::max((box[1] - box[0]).norm(), 1e-300);
  // A surface of area A meets ~1.5 A / h^2 cells of side h, and a clustered
  // surface has about twice as many faces as vertices: h = sqrt(3 A / target).
  // The estimate is refined from the count it gives (at most a few rounds).
  double cell = std::max(std::sqrt(3.0 * area / target), diagonal / (1 << 20));
  DisplayProxy proxy;
  for (int round = 0; round < 6; ++round) {
    proxy = clusteredProxy(mesh, clusterVertices(mesh, box[0], cell), cell);
    const int faces = proxy.mesh.numFaces();
    if (faces <= target) break;
    cell *= std::sqrt(double(faces) / target) * 1.05;
  }
  return proxy;
}

}  // namespace parting
