// Timing of occlusion marking on large meshes with 600 directions (the
// target: 400k faces, ~650 directions, all sets, <= 8 s on 2 cores), and the
// shortcut against the full test on every set of igea.
#include "core/occlusion.h"

#include "bench/subdivide.h"

#include "core/directions.h"
#include "core/face_sets.h"
#include "core/mesh_io.h"
#include "tests/support.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <map>

namespace parting {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
/// Process CPU time (all threads): the machine is shared, wall time is noisy.
double cpuSeconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

void timeMesh(const TriMesh& raw, const std::string& name, int directions, bool compareFull) {
  tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
  const TriMesh mesh = transformed(raw, unitCubeTransform(raw));
  const MeshTopology topo = buildTopology(mesh);
  const std::vector<Vec3> dirs = sampleDirections(directions);
  auto t = Clock::now();
  std::vector<CandidateSet> sets = buildCandidateSets(mesh, topo, dirs);
  const double setSeconds = secondsSince(t);
  size_t entries = 0;
  for (const CandidateSet& s : sets) entries += s.faces.size();
  std::vector<CandidateSet> reference = sets;

  OcclusionStats stats;
  t = Clock::now();
  const double cpu0 = cpuSeconds();
  markOccludedFaces(mesh, topo, sets, {}, {}, &stats);
  const double seconds = secondsSince(t), cpu = cpuSeconds() - cpu0;
  std::printf("[ info ] %s: %d faces, %zu directions, %zu sets (%zu entries, built in %.2f s): occlusion %.2f s on 2 "
              "threads (%.2f s CPU), %lld sets by shortcut, %lld occluded entries, %lld exact tests\n",
              name.c_str(), mesh.numFaces(), dirs.size(), sets.size(), entries, setSeconds, seconds, cpu,
              (long long)stats.setsShortcut, (long long)stats.occludedEntries, (long long)stats.pairsTested);
  // Timings are printed, not asserted: speed is judged by `parting bench` (README "Performance").
  if (!compareFull) return;
  t = Clock::now();
  markOccludedFaces(mesh, topo, reference, OcclusionOptions{true, false});
  std::printf("[ info ] %s: full pairwise test on every set %.2f s\n", name.c_str(), secondsSince(t));
  for (size_t i = 0; i < sets.size(); ++i) ASSERT_EQ(sets[i].flags, reference[i].flags) << "set " << i;
}

TEST(OcclusionSlow, Igea600Directions) {
  const auto path = test::sharedMesh("igea.ply");
  if (!path) GTEST_SKIP() << "igea.ply not found";
  timeMesh(loadMesh(*path).mesh, "igea", 600, false);
}

TEST(OcclusionSlow, IgeaShortcutEqualsFullTest) {
  const auto path = test::sharedMesh("igea.ply");
  if (!path) GTEST_SKIP() << "igea.ply not found";
  timeMesh(loadMesh(*path).mesh, "igea", 60, true);
}

TEST(OcclusionSlow, Subdivided400kFaces600Directions) {
  const auto path = test::sharedMesh("scorpion.ply");
  if (!path) GTEST_SKIP() << "scorpion.ply not found";
  timeMesh(bench::subdivideMidpoint(loadMesh(*path).mesh), "scorpion x4", 600, false);
}

}  // namespace
}  // namespace parting
