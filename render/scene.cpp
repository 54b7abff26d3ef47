#include "render/scene.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

namespace parting {

uint64_t newVersion() {
  static std::atomic<uint64_t> counter{1};
  return counter.fetch_add(1, std::memory_order_relaxed);
}

std::vector<uint32_t> packFaceData(const MeshTopology& topo, const std::vector<int>& facePart,
                                   const std::vector<ScenePart>& parts, const std::vector<Vec3>& normals,
                                   const std::vector<uint8_t>& noSeam, const std::vector<uint8_t>& noDeform,
                                   double minFacing) {
  const size_t n = topo.faceNeighbors.size();
  std::vector<uint32_t> data(n, kNoPart);
  auto word = [&](size_t f) {
    const int p = f < facePart.size() ? facePart[f] : -1;
    uint32_t w = (p >= 0 && p < static_cast<int>(kNoPart)) ? static_cast<uint32_t>(p) : kNoPart;
    for (int k = 0; k < 3; ++k) {
      const int g = topo.faceNeighbors[f][k];
      if (g >= 0 && p >= 0 && facePart[g] != p) w |= kFaceSeam0 << k;
    }
    // (C1): d^T n_t >= 0 for every face of the part (Sec 3); Eq. 17 for printing.
    if (p >= 0 && p < static_cast<int>(parts.size()) && f < normals.size() &&
        parts[p].direction.dot(normals[f]) < minFacing) {
      w |= kFaceViolating;
    }
    if (f < noSeam.size() && noSeam[f]) w |= kFaceNoSeam;
    if (f < noDeform.size() && noDeform[f]) w |= kFaceNoDeform;
    return w;
  };
  // Each face's word is its own: blocks in parallel (the UI thread packs
  // every labeling it shows; ~10 ms at 400k faces on one core).
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16384), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t f = range.begin(); f < range.end(); ++f) data[f] = word(f);
  });
  return data;
}

bool isClosedOutward(const TriMesh& mesh, const MeshTopology& topo) {
  if (mesh.F.empty()) return false;
  for (const auto& faces : topo.edgeFaces)
    if (faces[1] < 0) return false;
  return signedVolume(mesh) > 0.0;
}

Eigen::Vector3f partColor(int i) {
  // Hand-picked distinguishable colours first (muted enough that the red
  // violation highlight and the overlays stay recognisable on top).
  static const float palette[][3] = {
      {0.26f, 0.52f, 0.80f}, {0.95f, 0.62f, 0.20f}, {0.36f, 0.70f, 0.34f}, {0.68f, 0.45f, 0.78f},
      {0.93f, 0.85f, 0.35f}, {0.40f, 0.78f, 0.80f}, {0.85f, 0.55f, 0.65f}, {0.60f, 0.48f, 0.36f},
      {0.62f, 0.80f, 0.30f}, {0.50f, 0.55f, 0.90f}, {0.88f, 0.72f, 0.56f}, {0.30f, 0.62f, 0.55f}};
  constexpr int kPalette = sizeof(palette) / sizeof(palette[0]);
  if (i >= 0 && i < kPalette) return {palette[i][0], palette[i][1], palette[i][2]};
  const double h = std::fmod(0.13 + 0.618033988749895 * i, 1.0) * 6.0;  // HSV with s=0.55, v=0.85
  const double s = 0.55, v = 0.85, c = v * s, x = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0));
  const int sector = static_cast<int>(h);
  double r = 0, g = 0, b = 0;
  switch (sector) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  const double m = v - c;
  return {static_cast<float>(r + m), static_cast<float>(g + m), static_cast<float>(b + m)};
}

std::vector<ScenePart> makeSceneParts(const TriMesh& mesh, const std::vector<int>& facePart,
                                      const std::vector<Vec3>& directions) {
  std::vector<ScenePart> parts(directions.size());
  std::vector<double> area(directions.size(), 0.0);
  std::vector<Vec3> sum(directions.size(), Vec3::Zero());
  std::vector<double> top(directions.size(), -1e300);
  std::vector<Vec3> unit(directions.size());
  for (size_t p = 0; p < directions.size(); ++p) unit[p] = directions[p].normalized();
  for (int f = 0; f < mesh.numFaces() && f < static_cast<int>(facePart.size()); ++f) {
    const int p = facePart[f];
    if (p < 0 || p >= static_cast<int>(parts.size())) continue;
    const Face& t = mesh.F[f];
    const Vec3 &a = mesh.V[t[0]], &b = mesh.V[t[1]], &c = mesh.V[t[2]];
    const double w = 0.5 * (b - a).cross(c - a).norm();
    sum[p] += w * (a + b + c) / 3.0;
    area[p] += w;
    top[p] = std::max({top[p], unit[p].dot(a), unit[p].dot(b), unit[p].dot(c)});
  }
  for (size_t p = 0; p < parts.size(); ++p) {
    parts[p].direction = directions[p].normalized();
    parts[p].centroid = area[p] > 0 ? Vec3(sum[p] / area[p]) : Vec3::Zero();
    parts[p].color = partColor(static_cast<int>(p));
    const double h = area[p] > 0 ? top[p] - parts[p].direction.dot(parts[p].centroid) : 0.0;
    parts[p].anchor = parts[p].centroid + h * parts[p].direction;
  }
  return parts;
}

}  // namespace parting
