#include "core/mesh_topology.h"

#include "core/errors.h"

#include <algorithm>
#include <cstdint>
#include <string>

namespace parting {

MeshTopology buildTopology(const TriMesh& mesh) {
  const int nf = mesh.numFaces();
  // One record per half-edge: (min vertex, max vertex, face*3 + k), sorted so
  // that the half-edges of one undirected edge are adjacent. Sorting a flat
  // array keeps this O(n log n) without per-edge heap allocations.
  struct HalfEdge {
    int a, b, slot;
  };
  std::vector<HalfEdge> half(static_cast<size_t>(nf) * 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int v0 = mesh.F[f][k], v1 = mesh.F[f][(k + 1) % 3];
      half[f * 3 + k] = {std::min(v0, v1), std::max(v0, v1), f * 3 + k};
    }
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.a != y.a ? x.a < y.a : (x.b != y.b ? x.b < y.b : x.slot < y.slot);
  });

  MeshTopology topo;
  topo.faceEdges.assign(nf, {-1, -1, -1});
  topo.faceNeighbors.assign(nf, {-1, -1, -1});
  topo.edgeVertices.reserve(half.size() / 2 + 1);
  topo.edgeFaces.reserve(half.size() / 2 + 1);
  for (size_t i = 0; i < half.size();) {
    size_t j = i + 1;
    while (j < half.size() && half[j].a == half[i].a && half[j].b == half[i].b) ++j;
    if (j - i > 2)
      throw InputError("non-manifold edge between vertices " + std::to_string(half[i].a) + " and " +
                       std::to_string(half[i].b) + " (" + std::to_string(j - i) + " faces)");
    const int e = topo.numEdges();
    const int f0 = half[i].slot / 3, f1 = j - i == 2 ? half[i + 1].slot / 3 : -1;
    topo.edgeVertices.push_back({half[i].a, half[i].b});
    topo.edgeFaces.push_back({f0, f1});
    topo.faceEdges[f0][half[i].slot % 3] = e;
    if (f1 >= 0) {
      topo.faceEdges[f1][half[i + 1].slot % 3] = e;
      topo.faceNeighbors[f0][half[i].slot % 3] = f1;
      topo.faceNeighbors[f1][half[i + 1].slot % 3] = f0;
    }
    i = j;
  }
  return topo;
}

std::vector<int> faceComponents(const MeshTopology& topo, const std::vector<char>& inSet, int* count) {
  const int nf = static_cast<int>(topo.faceNeighbors.size());
  std::vector<int> comp(nf, -1);
  std::vector<int> stack;
  int next = 0;
  for (int seed = 0; seed < nf; ++seed) {
    if (!inSet[seed] || comp[seed] >= 0) continue;
    comp[seed] = next;
    stack.push_back(seed);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int g : topo.faceNeighbors[f])
        if (g >= 0 && inSet[g] && comp[g] < 0) {
          comp[g] = next;
          stack.push_back(g);
        }
    }
    ++next;
  }
  if (count) *count = next;
  return comp;
}

}  // namespace parting
