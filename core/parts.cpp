#include "core/parts.h"

#include <algorithm>
#include <numeric>

namespace parting {

std::vector<Part> extractParts(const MeshTopology& topo, const std::vector<int>& labels,
                               const std::vector<CandidateSet>& sets, std::vector<int>* facePart) {
  const int nf = static_cast<int>(labels.size());
  std::vector<int> comp(nf, -1);
  std::vector<Part> parts;
  std::vector<int> stack;
  for (int seed = 0; seed < nf; ++seed) {
    if (comp[seed] >= 0) continue;
    Part part;
    part.label = labels[seed];
    part.direction = sets[part.label].direction;
    const int id = static_cast<int>(parts.size());
    comp[seed] = id;
    stack.push_back(seed);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      part.faces.push_back(f);
      for (int g : topo.faceNeighbors[f])
        if (g >= 0 && comp[g] < 0 && labels[g] == part.label) {
          comp[g] = id;
          stack.push_back(g);
        }
    }
    std::sort(part.faces.begin(), part.faces.end());
    parts.push_back(std::move(part));
  }
  std::vector<int> order(parts.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (parts[a].faces.size() != parts[b].faces.size()) return parts[a].faces.size() > parts[b].faces.size();
    return parts[a].faces.front() < parts[b].faces.front();
  });
  std::vector<Part> sorted;
  std::vector<int> newId(parts.size());
  for (size_t i = 0; i < order.size(); ++i) {
    newId[order[i]] = static_cast<int>(i);
    sorted.push_back(std::move(parts[order[i]]));
  }
  if (facePart) {
    facePart->resize(nf);
    for (int f = 0; f < nf; ++f) (*facePart)[f] = newId[comp[f]];
  }
  return sorted;
}

TriMesh extractPartMesh(const TriMesh& mesh, const std::vector<int>& facePart, int part) {
  TriMesh out;
  std::vector<int> remap(mesh.V.size(), -1);
  for (int f = 0; f < mesh.numFaces(); ++f) {
    if (facePart[f] != part) continue;
    Face t;
    for (int k = 0; k < 3; ++k) {
      int& r = remap[mesh.F[f][k]];
      if (r < 0) {
        r = out.numVertices();
        out.V.push_back(mesh.V[mesh.F[f][k]]);
      }
      t[k] = r;
    }
    out.F.push_back(t);
  }
  return out;
}

}  // namespace parting
