#include "ui/snapshot.h"

#include <algorithm>
#include <numeric>

namespace parting {

double minFacing(const PipelineOptions& options) {
  if (options.process != Process::Print) return 0.0;
  PrintSettings s;
  s.overhangAngle = options.print.overhangAngle;
  return -s.cosLimit();
}

DeformedDisplay makeDeformedDisplay(const DeformedResult& deformed, double minFacing) {
  DeformedDisplay display;
  std::vector<Vec3> directions;
  for (const Part& p : deformed.parts) directions.push_back(p.direction);
  display.parts = makeSceneParts(deformed.deformed, deformed.deformedFacePart, directions);
  const MeshTopology topo = buildTopology(deformed.deformed);
  display.faceData = packFaceData(topo, deformed.deformedFacePart, display.parts, faceNormals(deformed.deformed), {}, {},
                                  minFacing);
  return display;
}

DisplayParts computeDisplayParts(const TriMesh& mesh, const MeshTopology& topology, const std::vector<Vec3>& normals,
                                 const std::vector<int>& labels, const std::vector<Vec3>& labelDirections) {
  const int n = mesh.numFaces();
  std::vector<int> component(n, -1), stack;
  std::vector<int> compLabel, compCount, compFirst;
  for (int seed = 0; seed < n; ++seed) {
    if (component[seed] >= 0 || seed >= static_cast<int>(labels.size()) || labels[seed] < 0) continue;
    const int id = static_cast<int>(compLabel.size());
    compLabel.push_back(labels[seed]);
    compFirst.push_back(seed);
    compCount.push_back(0);
    component[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      ++compCount[id];
      for (int g : topology.faceNeighbors[f]) {
        if (g >= 0 && component[g] < 0 && labels[g] == labels[seed]) component[g] = id, stack.push_back(g);
      }
    }
  }
  // Order as core/parts.h: decreasing face count, ties by smallest face index.
  std::vector<int> order(compLabel.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return compCount[a] != compCount[b] ? compCount[a] > compCount[b] : compFirst[a] < compFirst[b];
  });
  std::vector<int> rank(order.size());
  for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int>(i);
  DisplayParts parts;
  parts.facePart.assign(n, -1);
  parts.directions.resize(order.size());
  parts.labels.resize(order.size());
  parts.faceCounts.assign(order.size(), 0);
  parts.areas.assign(order.size(), 0.0);
  parts.violating.assign(order.size(), 0);
  for (size_t i = 0; i < order.size(); ++i) {
    const int l = compLabel[order[i]];
    parts.labels[i] = l;
    parts.directions[i] = l < static_cast<int>(labelDirections.size()) ? labelDirections[l] : Vec3::UnitZ();
  }
  for (int f = 0; f < n; ++f) {
    if (component[f] < 0) continue;
    const int p = rank[component[f]];
    parts.facePart[f] = p;
    ++parts.faceCounts[p];
    parts.areas[p] += faceArea(mesh, f);
    if (f < static_cast<int>(normals.size()) && parts.directions[p].dot(normals[f]) < 0) ++parts.violating[p];  // (C1)
  }
  return parts;
}

}  // namespace parting
