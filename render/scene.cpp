#include "render/scene.h"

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
  for (size_t f = 0; f < n; ++f) {
    const int p = f < facePart.size() ? facePart[f] : -1;
    uint32_t word = (p >= 0 && p < static_cast<int>(kNoPart)) ? static_cast<uint32_t>(p) : kNoPart;
    for (int k = 0; k < 3; ++k) {
      const int g = topo.faceNeighbors[f][k];
      if (g >= 0 && p >= 0 && facePart[g] != p) word |= kFaceSeam0 << k;
    }
    // (C1): d^T n_t >= 0 for every face of the part (Sec 3); Eq. 17 for printing.
    if (p >= 0 && p < static_cast<int>(parts.size()) && f < normals.size() &&
        parts[p].direction.dot(normals[f]) < minFacing) {
      word |= kFaceViolating;
    }
    if (f < noSeam.size() && noSeam[f]) word |= kFaceNoSeam;
    if (f < noDeform.size() && noDeform[f]) word |= kFaceNoDeform;
    data[f] = word;
  }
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
  for (int f = 0; f < mesh.numFaces() && f < static_cast<int>(facePart.size()); ++f) {
    const int p = facePart[f];
    if (p < 0 || p >= static_cast<int>(parts.size())) continue;
    const double a = faceArea(mesh, f);
    const Face& t = mesh.F[f];
    sum[p] += a * (mesh.V[t[0]] + mesh.V[t[1]] + mesh.V[t[2]]) / 3.0;
    area[p] += a;
    for (int k = 0; k < 3; ++k) top[p] = std::max(top[p], directions[p].normalized().dot(mesh.V[t[k]]));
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
