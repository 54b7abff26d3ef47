#include "core/constraint_check.h"

#include <algorithm>

namespace parting {
namespace {

/// Entry index of face f in a set, or -1.
int entryOf(const CandidateSet& set, int f) {
  const auto it = std::lower_bound(set.faces.begin(), set.faces.end(), f);
  return it != set.faces.end() && *it == f ? static_cast<int>(it - set.faces.begin()) : -1;
}

bool setAccepts(const CandidateSet& set, const std::vector<int>& faces, const std::vector<uint8_t>& noDeform) {
  for (int f : faces) {
    const int e = entryOf(set, f);
    if (e < 0) return false;
    if (f < static_cast<int>(noDeform.size()) && noDeform[f] && (set.flags[e] & kFlipped)) return false;
  }
  return true;
}

/// Edge-connected components of no-seam faces, each closed by its neighbours.
std::vector<std::vector<int>> noSeamRegions(const MeshTopology& topo, const std::vector<uint8_t>& noSeam) {
  const int n = static_cast<int>(topo.faceNeighbors.size());
  std::vector<int> seen(n, -1);
  std::vector<std::vector<int>> regions;
  for (int seed = 0; seed < n && seed < static_cast<int>(noSeam.size()); ++seed) {
    if (!noSeam[seed] || seen[seed] >= 0) continue;
    const int id = static_cast<int>(regions.size());
    std::vector<int> region{seed}, stack{seed};
    seen[seed] = id;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int g : topo.faceNeighbors[f]) {
        if (g < 0 || seen[g] == id) continue;
        seen[g] = id;
        region.push_back(g);                 // a neighbour shares the label
        if (noSeam[g]) stack.push_back(g);   // a no-seam neighbour extends the region
      }
    }
    std::sort(region.begin(), region.end());
    regions.push_back(std::move(region));
  }
  return regions;
}

}  // namespace

std::vector<ConstraintIssue> checkConstraintFeasibility(const MeshTopology& topology,
                                                        const std::vector<CandidateSet>& sets,
                                                        const UserConstraints& constraints) {
  std::vector<ConstraintIssue> issues;
  // No-deformation faces: some label where (C1) holds.
  std::vector<uint8_t> satisfiable(constraints.noDeform.size(), 0);
  for (const CandidateSet& set : sets) {
    for (size_t i = 0; i < set.faces.size(); ++i) {
      const int f = set.faces[i];
      if (f < static_cast<int>(satisfiable.size()) && !(set.flags[i] & kFlipped)) satisfiable[f] = 1;
    }
  }
  std::vector<int> stuck;
  for (size_t f = 0; f < constraints.noDeform.size(); ++f) {
    if (constraints.noDeform[f] && !satisfiable[f]) stuck.push_back(static_cast<int>(f));
  }
  if (!stuck.empty()) {
    issues.push_back({std::to_string(stuck.size()) + " no-deformation faces (first: face " + std::to_string(stuck[0]) +
                          ") satisfy (C1) for no candidate direction",
                      stuck});
  }
  // No-seam regions: one set must hold the whole closed region.
  for (const std::vector<int>& region : noSeamRegions(topology, constraints.noSeam)) {
    const bool ok = std::any_of(sets.begin(), sets.end(),
                                [&](const CandidateSet& s) { return setAccepts(s, region, constraints.noDeform); });
    if (!ok) {
      issues.push_back({"no-seam region around face " + std::to_string(region[0]) + " (" +
                            std::to_string(region.size()) + " faces) fits in no single height-field set",
                        region});
    }
  }
  return issues;
}

}  // namespace parting
