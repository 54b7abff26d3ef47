#include "bench/reference_occlusion.h"

#include "core/overlap.h"
#include "core/projection.h"

#include <CGAL/Bbox_2.h>
#include <CGAL/box_intersection_d.h>

namespace parting::bench {

namespace {

using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 2, int>;

std::vector<uint8_t> occludedInSet(const TriMesh& mesh, const CandidateSet& set, int64_t* pairs) {
  const ProjectionFrame frame = makeFrame(set.direction);
  std::vector<std::array<Vec2, 3>> tri(set.faces.size());
  std::vector<Box> boxes;
  boxes.reserve(set.faces.size());
  for (size_t i = 0; i < set.faces.size(); ++i) {
    const Face& f = mesh.F[set.faces[i]];
    for (int k = 0; k < 3; ++k) tri[i][k] = frame.project(mesh.V[f[k]]);
    const CGAL::Bbox_2 box(std::min({tri[i][0].x(), tri[i][1].x(), tri[i][2].x()}),
                           std::min({tri[i][0].y(), tri[i][1].y(), tri[i][2].y()}),
                           std::max({tri[i][0].x(), tri[i][1].x(), tri[i][2].x()}),
                           std::max({tri[i][0].y(), tri[i][1].y(), tri[i][2].y()}));
    boxes.emplace_back(box, static_cast<int>(i));
  }
  std::vector<uint8_t> occluded(set.faces.size(), 0);
  int64_t tested = 0;
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), [&](const Box& a, const Box& b) {
    ++tested;
    const auto& ta = tri[a.info()];
    const auto& tb = tri[b.info()];
    if (trianglesOverlap2D(ta[0], ta[1], ta[2], tb[0], tb[1], tb[2])) occluded[a.info()] = occluded[b.info()] = 1;
  });
  if (pairs) *pairs += tested;
  return occluded;
}

}  // namespace

std::vector<std::vector<uint8_t>> referenceOccludedEntries(const TriMesh& mesh, const std::vector<CandidateSet>& sets,
                                                           int64_t* pairsTested) {
  std::vector<std::vector<uint8_t>> out;
  out.reserve(sets.size());
  for (const CandidateSet& set : sets) out.push_back(occludedInSet(mesh, set, pairsTested));
  return out;
}

}  // namespace parting::bench
