#include "core/small_parts.h"

#include <algorithm>

namespace parting {

std::vector<Absorption> proposeAbsorptions(const TriMesh& mesh, const MeshTopology& topology,
                                           const std::vector<Vec3>& normals, const std::vector<double>& areas,
                                           const std::vector<Part>& parts, const std::vector<int>& facePart,
                                           const std::vector<uint8_t>& fixed, const std::vector<Absorption>& refused,
                                           const std::vector<int>& skip, const SmallPartOptions& options) {
  const int count = static_cast<int>(parts.size());
  if (count < 2 || !(options.maxAreaShare > 0.0)) return {};
  std::vector<double> partArea(count, 0.0);
  double total = 0.0;
  for (size_t f = 0; f < facePart.size(); ++f) partArea[facePart[f]] += areas[f], total += areas[f];
  const double limit = options.maxAreaShare * total;
  std::vector<char> skipped(count, 0);
  for (const int p : skip) skipped[p] = 1;
  const auto isFixed = [&](int f) { return static_cast<size_t>(f) < fixed.size() && fixed[f]; };

  std::vector<double> seam(count, 0.0);
  std::vector<char> seen(count, 0);
  std::vector<int> neighbours;
  std::vector<Absorption> offers;
  for (int p = 0; p < count; ++p) {
    if (partArea[p] > limit || skipped[p]) continue;
    const std::vector<int>& faces = parts[p].faces;
    if (std::any_of(faces.begin(), faces.end(), isFixed)) continue;
    neighbours.clear();
    for (const int f : faces)
      for (const int e : topology.faceEdges[f]) {
        const int g = topology.otherFace(e, f);
        if (g < 0) continue;
        const int q = facePart[g];
        if (q == p || partArea[q] <= limit) continue;  // small parts give, large ones take
        if (!seen[q]) seen[q] = 1, neighbours.push_back(q);
        const auto& ev = topology.edgeVertices[e];
        seam[q] += (mesh.V[ev[0]] - mesh.V[ev[1]]).norm();
      }
    int best = -1;
    double bestLean = 0.0;
    for (const int q : neighbours) {
      if (std::find(refused.begin(), refused.end(), Absorption{p, q}) != refused.end()) continue;
      double lean = 0.0;  // how far the part's faces turn away from q's direction (Sec 6 must undo it)
      for (const int f : faces) lean += areas[f] * std::max(0.0, -normals[f].dot(parts[q].direction));
      if (best < 0 || lean < bestLean || (lean == bestLean && seam[q] > seam[best])) best = q, bestLean = lean;
    }
    for (const int q : neighbours) seen[q] = 0, seam[q] = 0.0;
    if (best >= 0) offers.push_back({p, best});
  }
  // One offer per receiving part, the smallest giver's: a refused offer then
  // takes no other down with it, and the smallest parts, the likeliest to be
  // taken, go first.
  std::stable_sort(offers.begin(), offers.end(),
                   [&](const Absorption& a, const Absorption& b) { return partArea[a.part] < partArea[b.part]; });
  std::vector<char> receiving(count, 0);
  std::vector<Absorption> first;
  for (const Absorption& a : offers)
    if (!receiving[a.into]) receiving[a.into] = 1, first.push_back(a);
  return first;
}

std::vector<int> applyAbsorptions(std::vector<int> labels, const std::vector<Part>& parts,
                                  const std::vector<Absorption>& offers) {
  for (const Absorption& a : offers)
    for (const int f : parts[a.part].faces) labels[f] = parts[a.into].label;
  return labels;
}

}  // namespace parting
