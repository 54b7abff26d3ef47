// Timing of the direction and candidate-set stages at the target scale
// (Sec 7.1: the bulk of the computation): igea (269k faces) and skull
// subdivided 1-to-4 (400k faces), 600 directions plus refinement, 2 threads.
#include "core/build_volume.h"
#include "core/directions.h"
#include "core/face_sets.h"
#include "core/mesh_io.h"
#include "tests/support.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

#include "bench/subdivide.h"

namespace parting {
namespace {

long peakRssKb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void measure(const std::string& name, const TriMesh& mesh) {
  const MeshTopology topo = buildTopology(mesh);
  tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
  auto t0 = std::chrono::steady_clock::now();
  const auto uniform = sampleDirections(600);
  const auto score = largestFrontComponentArea(mesh, topo, faceAreas(mesh), faceNormals(mesh), uniform);
  const auto dirs = refineDirections(uniform, score);
  const double tDirs = seconds(t0);
  t0 = std::chrono::steady_clock::now();
  const auto sets = buildCandidateSets(mesh, topo, dirs);
  const double tSets = seconds(t0);
  size_t entries = 0, flipped = 0;
  for (const auto& s : sets) {
    entries += s.faces.size();
    for (uint8_t f : s.flags) flipped += f != 0;
  }
  t0 = std::chrono::steady_clock::now();
  BuildVolumeOptions bv;
  bv.size = Vec3(0.5, 0.5, 0.5);
  const auto trimmed = trimToBuildVolume(mesh, topo, sets, bv);
  const double tTrim = seconds(t0);
  std::printf("[ measure ] %s: %d faces, %zu directions: scores+refine %.2f s, sets %.2f s -> %zu sets, %zu entries "
              "(%zu flipped); trim to 0.5^3 %.2f s -> %zu sets; peak RSS %ld MB (2 threads)\n",
              name.c_str(), mesh.numFaces(), dirs.size(), tDirs, tSets, sets.size(), entries, flipped, tTrim,
              trimmed.size(), peakRssKb() / 1024);
  EXPECT_GT(sets.size(), dirs.size() / 2);
  for (const auto& s : trimmed)
    ASSERT_TRUE(fitsBuildVolume(faceSetVertices(mesh, s.faces), s.direction, bv.size));
}

TriMesh unitMesh(const std::string& file) {
  const TriMesh raw = loadMesh(file).mesh;
  return transformed(raw, unitCubeTransform(raw));
}

TEST(FaceSetsSlow, Igea) {
  const auto path = test::sharedMesh("igea.ply");
  if (!path) GTEST_SKIP() << "igea.ply not found";
  measure("igea", unitMesh(*path));
}

TEST(FaceSetsSlow, SkullSubdivided400k) {
  const auto path = test::sharedMesh("skull.ply");
  if (!path) GTEST_SKIP() << "skull.ply not found";
  const TriMesh coarse = unitMesh(*path);
  const TriMesh mesh = bench::subdivideMidpoint(coarse);
  ASSERT_EQ(mesh.numFaces(), 4 * coarse.numFaces());
  measure("skull x4", mesh);
}

TEST(FaceSetsSlow, IgeaIndependentOfThreadCount) {
  const auto path = test::sharedMesh("igea.ply");
  if (!path) GTEST_SKIP() << "igea.ply not found";
  const TriMesh mesh = unitMesh(*path);
  const MeshTopology topo = buildTopology(mesh);
  const auto dirs = sampleDirections(200);
  std::vector<CandidateSet> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = buildCandidateSets(mesh, topo, dirs);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = buildCandidateSets(mesh, topo, dirs);
  }
  ASSERT_EQ(one.size(), two.size());
  for (size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one[i].faces, two[i].faces);
    ASSERT_EQ(one[i].flags, two[i].flags);
    ASSERT_EQ(one[i].direction, two[i].direction);
  }
}

}  // namespace
}  // namespace parting
