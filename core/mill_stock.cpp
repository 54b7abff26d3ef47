#include "core/mill_stock.h"

#include <algorithm>
#include <cstdint>

namespace parting {

std::vector<std::array<int, 2>> boundaryEdges(const TriMesh& mesh) {
  // Half-edges sorted by their undirected key; a key seen once is boundary.
  std::vector<std::pair<uint64_t, std::array<int, 2>>> half;
  half.reserve(mesh.F.size() * 3);
  for (const Face& t : mesh.F)
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = static_cast<uint32_t>(t[k]), b = static_cast<uint32_t>(t[(k + 1) % 3]);
      half.push_back({std::min(a, b) << 32 | std::max(a, b), {t[k], t[(k + 1) % 3]}});
    }
  std::sort(half.begin(), half.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::array<int, 2>> out;
  for (size_t i = 0; i < half.size();) {
    size_t j = i + 1;
    while (j < half.size() && half[j].first == half[i].first) ++j;
    if (j - i == 1) out.push_back(half[i].second);
    i = j;
  }
  return out;
}

TriMesh millStock(const TriMesh& part, double baseZ) {
  TriMesh solid = part;
  const int n = part.numVertices();
  // Base vertices n..2n-1: every part vertex dropped onto the base plane.
  for (int v = 0; v < n; ++v) solid.V.emplace_back(part.V[v].x(), part.V[v].y(), baseZ);
  // Walls: a boundary edge a->b runs counter-clockwise around the footprint
  // seen from +z (outer loops) or clockwise (holes); the quad a, b, b', a'
  // below it then faces away from the part in both cases.
  for (const auto& [a, b] : boundaryEdges(part)) {
    solid.F.push_back({b, a, a + n});
    solid.F.push_back({b, a + n, b + n});
  }
  // Base: the footprint triangulation facing -z.
  for (const Face& t : part.F) solid.F.push_back({t[0] + n, t[2] + n, t[1] + n});
  return solid;
}

}  // namespace parting
