#include "core/set_repair.h"

#include <algorithm>

namespace parting {

// Why 60 degrees, and why everywhere the second time: taking the faces out
// of the part's own set only moves the fold to the next label (spot, 200
// directions: 3.5% of the diagonal after 3 rounds, 3.05% after 10; within 60
// degrees 1.27% after 3, 10 parts instead of 6), and out of every set at once
// costs parts wherever a fold could have been unfolded (bimba: 8 parts -> 24).
// On skull at 600 directions the same fold failed under directions spread over
// the sphere, round after round (1,609 and 2,411 of the faces taken in rounds
// 1 and 3 had been taken before); taking those out everywhere passes the
// check after 3 rounds (70 parts, 1.42%) where the 60-degree rule alone needed
// 4 (64 parts, 2.01%).
int64_t removeFlippedEntries(std::vector<CandidateSet>& sets, const std::vector<Part>& parts,
                             const std::vector<int>& facePart, const std::vector<int>& badParts,
                             const std::vector<double>& areas, std::vector<char>& takenBefore) {
  constexpr double kCosNeighbourhood = 0.5;  // cos 60 degrees
  const int nf = static_cast<int>(facePart.size());
  std::vector<char> take(nf, 0);
  for (const int p : badParts) {
    const CandidateSet& own = sets[parts[p].label];
    for (size_t i = 0; i < own.faces.size(); ++i)
      if ((own.flags[i] & kFlipped) && facePart[own.faces[i]] == p) take[own.faces[i]] = 1;
  }
  takenBefore.resize(nf, 0);
  std::vector<char> everywhere(nf, 0);  // taken again: out of every set that flags it flipped
  for (int f = 0; f < nf; ++f) {
    everywhere[f] = take[f] && takenBefore[f];
    takenBefore[f] = takenBefore[f] || take[f];
  }
  std::vector<int> membership(nf, 0);
  for (const CandidateSet& s : sets)
    for (const int f : s.faces) ++membership[f];
  int64_t removed = 0;
  for (CandidateSet& s : sets) {
    CandidateSet kept;
    kept.direction = s.direction;
    for (size_t i = 0; i < s.faces.size(); ++i) {
      const int f = s.faces[i];
      const bool near = everywhere[f] || parts[facePart[f]].direction.dot(s.direction) >= kCosNeighbourhood;
      const bool out = take[f] && (s.flags[i] & kFlipped) && membership[f] > 1 && near;
      if (out) {
        --membership[f];
        ++removed;
        continue;
      }
      kept.faces.push_back(f);
      kept.flags.push_back(s.flags[i]);
      kept.area += areas[f];
    }
    if (kept.faces.size() != s.faces.size()) s = std::move(kept);
  }
  return removed;
}

std::vector<int> relabelRemoved(const MeshTopology& topo, const std::vector<CandidateSet>& sets,
                                std::vector<int> labels) {
  const auto entry = [&](int l, int f) -> int {
    const std::vector<int>& faces = sets[l].faces;
    const auto it = std::lower_bound(faces.begin(), faces.end(), f);
    return it != faces.end() && *it == f ? static_cast<int>(it - faces.begin()) : -1;
  };
  std::vector<int> pending;
  std::vector<char> isPending(labels.size(), 0);
  for (size_t f = 0; f < labels.size(); ++f)
    if (entry(labels[f], static_cast<int>(f)) < 0) pending.push_back(static_cast<int>(f)), isPending[f] = 1;
  if (pending.empty()) return labels;
  std::vector<std::vector<std::pair<int, uint8_t>>> options(labels.size());  // only for pending faces
  for (size_t l = 0; l < sets.size(); ++l)
    for (size_t i = 0; i < sets[l].faces.size(); ++i)
      if (isPending[sets[l].faces[i]]) options[sets[l].faces[i]].emplace_back(static_cast<int>(l), sets[l].flags[i]);
  for (const int f : pending) {
    int best = -1, bestScore = -1;
    for (const auto& [l, flag] : options[f]) {
      bool neighbour = false;
      for (const int e : topo.faceEdges[f]) {
        const int g = topo.otherFace(e, f);
        neighbour = neighbour || (g >= 0 && labels[g] == l);
      }
      const int score = 2 * (flag == 0) + neighbour;
      if (score > bestScore) best = l, bestScore = score;
    }
    labels[f] = best;  // every removed entry left the face in another set
  }
  return labels;
}

}  // namespace parting
