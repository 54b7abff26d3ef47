// Occlusion marking (core/occlusion.h): known answers on generated meshes and
// the boundary shortcut against the full pairwise test on real meshes.
#include "core/occlusion.h"

#include "core/directions.h"
#include "core/face_sets.h"
#include "core/mesh_io.h"
#include "core/overlap.h"
#include "core/projection.h"
#include "tests/support.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace parting {
namespace {

CandidateSet wholeMeshSet(const TriMesh& mesh, const Vec3& d) {
  CandidateSet set;
  set.direction = d.normalized();
  for (int f = 0; f < mesh.numFaces(); ++f) {
    set.faces.push_back(f);
    set.flags.push_back(faceAreaVector(mesh, f).dot(d) < 0 ? kFlipped : 0);
  }
  return set;
}

std::vector<int> occludedFaces(const CandidateSet& set) {
  std::vector<int> out;
  for (size_t i = 0; i < set.faces.size(); ++i)
    if (set.flags[i] & kOccluded) out.push_back(set.faces[i]);
  return out;
}

/// O(n^2) reference: every pair of the set through trianglesOverlap2D only.
std::vector<int> bruteForceOccluded(const TriMesh& mesh, const CandidateSet& set) {
  const ProjectionFrame frame = makeFrame(set.direction);
  std::vector<Vec2> p(mesh.V.size());
  for (size_t v = 0; v < mesh.V.size(); ++v) p[v] = frame.project(mesh.V[v]);
  std::vector<char> hit(set.faces.size(), 0);
  for (size_t i = 0; i < set.faces.size(); ++i)
    for (size_t j = i + 1; j < set.faces.size(); ++j) {
      const Face &a = mesh.F[set.faces[i]], &b = mesh.F[set.faces[j]];
      if (trianglesOverlap2D(p[a[0]], p[a[1]], p[a[2]], p[b[0]], p[b[1]], p[b[2]])) hit[i] = hit[j] = 1;
    }
  std::vector<int> out;
  for (size_t i = 0; i < set.faces.size(); ++i)
    if (hit[i]) out.push_back(set.faces[i]);
  return out;
}

/// Marks one set and returns whether the shortcut decided it.
bool markOne(const TriMesh& mesh, CandidateSet& set, const OcclusionOptions& options = {}) {
  const MeshTopology topo = buildTopology(mesh);
  std::vector<CandidateSet> sets{set};
  OcclusionStats stats;
  markOccludedFaces(mesh, topo, sets, options, {}, &stats);
  EXPECT_EQ(stats.setsScanned, 1);
  EXPECT_EQ(stats.occludedEntries, int64_t(occludedFaces(sets[0]).size()));
  set = sets[0];
  return stats.setsShortcut == 1;
}

TEST(Occlusion, SpiralRampOverlapsFirstAndLastHalfTurn) {
  const int steps = 96, across = 4;
  const TriMesh ramp = test::makeSpiralRamp(1.5, steps, across);
  CandidateSet set = wholeMeshSet(ramp, Vec3::UnitZ());
  EXPECT_FALSE(markOne(ramp, set));  // the projected boundary self-intersects
  const std::vector<int> marked = occludedFaces(set);
  EXPECT_EQ(marked, bruteForceOccluded(ramp, set));
  // Step i spans angle [i, i+1] * 3 pi / steps: half a turn is steps / 3 steps.
  std::vector<int> expected;
  for (int f = 0; f < ramp.numFaces(); ++f) {
    const int step = f / (2 * across);
    if (step < steps / 3 || step >= 2 * steps / 3) expected.push_back(f);
  }
  EXPECT_EQ(marked, expected);

  // The paper's rule marks only the lower layer: the first half turn.
  CandidateSet lower = wholeMeshSet(ramp, Vec3::UnitZ());
  markOne(ramp, lower, OcclusionOptions{false, true});
  const std::vector<int> firstHalf(expected.begin(), expected.begin() + expected.size() / 2);
  EXPECT_EQ(occludedFaces(lower), firstHalf);
}

TEST(Occlusion, ShortRampAndHemisphereHaveNone) {
  const TriMesh ramp = test::makeSpiralRamp(0.9);
  CandidateSet set = wholeMeshSet(ramp, Vec3::UnitZ());
  EXPECT_TRUE(markOne(ramp, set));
  EXPECT_TRUE(occludedFaces(set).empty());

  const TriMesh hemi = test::makeHemisphere(12, 40);
  CandidateSet top = wholeMeshSet(hemi, Vec3::UnitZ());
  EXPECT_TRUE(markOne(hemi, top));
  EXPECT_TRUE(occludedFaces(top).empty());
  // Slightly tilted: still a height field, still decided by the boundary.
  CandidateSet tilted = wholeMeshSet(hemi, Vec3(0.05, -0.02, 1));
  EXPECT_TRUE(markOne(hemi, tilted));
  EXPECT_TRUE(occludedFaces(tilted).empty());
}

/// A strip along x: a lower layer at z = 0 (x in [0, 2]), a ramp up to z = h
/// at x = 2.2, an upper layer back to x = 0.5 (facing -z, "flipped").
TriMesh makeFold(int n = 20, double h = 0.2) {
  std::vector<Vec3> spine;
  for (int i = 0; i <= n; ++i) spine.push_back({2.0 * i / n, 0, 0});
  spine.push_back({2.1, 0, h / 2});
  spine.push_back({2.2, 0, h});
  for (int i = 1; i <= n; ++i) spine.push_back({2.2 - 1.7 * i / n, 0, h});
  TriMesh m;
  for (const Vec3& s : spine)
    for (double y : {0.0, 0.5, 1.0}) m.V.push_back(s + Vec3(0, y, 0));
  for (int i = 0; i + 1 < int(spine.size()); ++i)
    for (int k = 0; k < 2; ++k) {
      const int a = 3 * i + k, b = a + 3;
      m.F.push_back({a, b, b + 1});
      m.F.push_back({a, b + 1, a + 1});
    }
  return m;
}

TEST(Occlusion, FoldIsMarkedOnBothLayers) {
  const TriMesh fold = makeFold();
  CandidateSet set = wholeMeshSet(fold, Vec3::UnitZ());
  markOne(fold, set);
  const std::vector<int> marked = occludedFaces(set);
  EXPECT_EQ(marked, bruteForceOccluded(fold, set));
  int lower = 0, upper = 0;
  for (int f : marked) (faceAreaVector(fold, f).z() > 0 ? lower : upper) += 1;
  EXPECT_GT(lower, 20);
  EXPECT_GT(upper, 20);
  // Every upper-layer face lies over the lower layer or the ramp: all marked.
  for (size_t i = 0; i < set.faces.size(); ++i)
    if (faceAreaVector(fold, set.faces[i]).z() < 0) EXPECT_TRUE(set.flags[i] & kOccluded) << "face " << set.faces[i];
  // The full test agrees.
  CandidateSet full = wholeMeshSet(fold, Vec3::UnitZ());
  markOne(fold, full, OcclusionOptions{true, false});
  EXPECT_EQ(occludedFaces(full), marked);
}

/// A flat grid on [0,1]^2 and a set leaving out two faces at the centre
/// vertex: the set has a pinch vertex (two fans), two holes touching there.
TEST(Occlusion, PinchVertexStillTakesTheShortcut) {
  const int n = 8;
  TriMesh grid;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) grid.V.push_back({double(x) / n, double(y) / n, 0.01 * x * y});
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int a = y * (n + 1) + x, b = a + 1, c = a + n + 2, d = a + n + 1;
      grid.F.push_back({a, b, c});
      grid.F.push_back({a, c, d});
    }
  const int centre = (n / 2) * (n + 1) + n / 2;
  std::vector<int> incident;
  for (int f = 0; f < grid.numFaces(); ++f)
    for (int v : grid.F[f])
      if (v == centre) incident.push_back(f);
  ASSERT_EQ(incident.size(), 6u);
  CandidateSet set;
  for (int f = 0; f < grid.numFaces(); ++f)
    if (f != incident[0] && f != incident[3]) set.faces.push_back(f), set.flags.push_back(0);
  EXPECT_TRUE(markOne(grid, set));
  EXPECT_TRUE(occludedFaces(set).empty());
}

/// A helicoidal fan around one apex vertex: 1.5 turns of triangles
/// (apex, p_i, p_i+1). Overlapping front faces share one vertex.
TEST(Occlusion, SpiralFanAroundOneVertex) {
  TriMesh fan;
  fan.V.push_back({0, 0, 0});
  const int steps = 60;
  for (int i = 0; i <= steps; ++i) {
    const double t = 3 * M_PI * i / steps;
    fan.V.push_back({std::cos(t), std::sin(t), 0.1 * t});
  }
  for (int i = 0; i < steps; ++i) fan.F.push_back({0, 1 + i, 2 + i});
  CandidateSet set = wholeMeshSet(fan, Vec3::UnitZ());
  markOne(fan, set);
  const std::vector<int> marked = occludedFaces(set);
  EXPECT_EQ(marked, bruteForceOccluded(fan, set));
  EXPECT_GE(marked.size(), 40u);
}

TEST(Occlusion, RejectsInconsistentSetsAndHonoursCancel) {
  const TriMesh ramp = test::makeSpiralRamp(0.9);
  const MeshTopology topo = buildTopology(ramp);
  std::vector<CandidateSet> sets{wholeMeshSet(ramp, Vec3::UnitZ())};
  sets[0].flags.pop_back();
  EXPECT_THROW(markOccludedFaces(ramp, topo, sets), InputError);
  sets[0] = wholeMeshSet(ramp, Vec3::UnitZ());
  sets[0].faces.back() = ramp.numFaces();
  EXPECT_THROW(markOccludedFaces(ramp, topo, sets), InputError);
  sets[0] = wholeMeshSet(ramp, Vec3::UnitZ());
  std::atomic<bool> cancel{true};
  Progress progress;
  progress.cancel = &cancel;
  EXPECT_THROW(markOccludedFaces(ramp, topo, sets, {}, progress), Cancelled);
}

TEST(Occlusion, OverlappingFacePairsUsesGlobalIds) {
  const TriMesh ramp = test::makeSpiralRamp(1.5, 96, 4);
  // Faces of step 0 and step 64 (the same angles one turn apart), listed in reverse.
  std::vector<int> faces;
  for (int f = 8 * 64 + 7; f >= 8 * 64; --f) faces.push_back(f);
  for (int f = 7; f >= 0; --f) faces.push_back(f);
  const auto pairs = overlappingFacePairs(ramp, faces, Vec3::UnitZ());
  ASSERT_FALSE(pairs.empty());
  for (const auto& [f, g] : pairs) {
    EXPECT_LT(f, 8);
    EXPECT_GE(g, 8 * 64);
  }
  EXPECT_TRUE(std::is_sorted(pairs.begin(), pairs.end()));
}

/// Real meshes: candidate sets over Fibonacci directions; the shortcut must
/// mark exactly what the full test marks, and not depend on the thread count.
class OcclusionRealMesh : public ::testing::TestWithParam<const char*> {};

TEST_P(OcclusionRealMesh, ShortcutEqualsFullTest) {
  const auto path = test::sharedMesh(GetParam());
  if (!path) GTEST_SKIP() << GetParam() << " not found in ../shared/meshes";
  const TriMesh raw = loadMesh(*path).mesh;
  const TriMesh mesh = transformed(raw, unitCubeTransform(raw));
  const MeshTopology topo = buildTopology(mesh);
  const std::vector<CandidateSet> sets = buildCandidateSets(mesh, topo, sampleDirections(50));
  ASSERT_GT(sets.size(), 20u);

  std::vector<CandidateSet> fast = sets, full = sets, serial = sets;
  OcclusionStats fastStats, fullStats;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  markOccludedFaces(mesh, topo, fast, {}, {}, &fastStats);
  const auto t1 = Clock::now();
  markOccludedFaces(mesh, topo, full, OcclusionOptions{true, false}, {}, &fullStats);
  const auto t2 = Clock::now();
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    markOccludedFaces(mesh, topo, serial);
  }
  int withOcclusion = 0;
  for (size_t i = 0; i < sets.size(); ++i) {
    ASSERT_EQ(fast[i].flags, full[i].flags) << "set " << i;
    ASSERT_EQ(serial[i].flags, fast[i].flags) << "set " << i;
    withOcclusion += !occludedFaces(fast[i]).empty();
  }
  EXPECT_EQ(fastStats.occludedEntries, fullStats.occludedEntries);
  EXPECT_GT(fastStats.setsShortcut, int64_t(sets.size()) / 4);
  EXPECT_GT(withOcclusion, 0);
  const double fastMs = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double fullMs = std::chrono::duration<double, std::milli>(t2 - t1).count();
  std::printf("[ info ] %s: %zu sets, %lld by shortcut, %d with occlusion, %lld entries; %.0f ms (full test %.0f ms)\n",
              GetParam(), sets.size(), (long long)fastStats.setsShortcut, withOcclusion,
              (long long)fastStats.occludedEntries, fastMs, fullMs);

  // A few sets against the O(n^2) reference (independent of the grid).
  for (size_t i = 0; i < sets.size(); i += sets.size() / 3)
    if (sets[i].faces.size() < 4000) EXPECT_EQ(occludedFaces(fast[i]), bruteForceOccluded(mesh, fast[i])) << i;
}

INSTANTIATE_TEST_SUITE_P(Meshes, OcclusionRealMesh, ::testing::Values("spot.ply", "bimba.ply"));

}  // namespace
}  // namespace parting
