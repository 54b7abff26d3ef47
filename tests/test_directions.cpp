// Sec 4 / 4.3: direction sampling, adaptive refinement and its score.
#include "core/directions.h"

#include "core/errors.h"
#include "core/mesh_io.h"
#include "tests/support.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

namespace parting {
namespace {

double angle(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(a.dot(b), -1.0, 1.0)); }

TEST(SampleDirections, CountUnitAndDeterministic) {
  for (int n : {1, 2, 7, 600}) {
    const auto dirs = sampleDirections(n);
    ASSERT_EQ(static_cast<int>(dirs.size()), n);
    for (const Vec3& d : dirs) EXPECT_NEAR(d.norm(), 1.0, 1e-14);
    EXPECT_EQ(dirs, sampleDirections(n));
  }
  EXPECT_TRUE(sampleDirections(0).empty());
  EXPECT_TRUE(sampleDirections(-3).empty());
}

TEST(SampleDirections, NearUniform) {
  const int n = 600;
  const auto dirs = sampleDirections(n);
  const double spacing = std::sqrt(4.0 * M_PI / n);  // ~0.145 rad for 600
  double minAngle = M_PI;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) minAngle = std::min(minAngle, angle(dirs[i], dirs[j]));
  EXPECT_GT(minAngle, 0.6 * spacing);
  // Covering: no point of the sphere is far from a sample.
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  double worst = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const Vec3 p = Vec3(g(rng), g(rng), g(rng)).normalized();
    double best = M_PI;
    for (const Vec3& d : dirs) best = std::min(best, angle(p, d));
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 0.8 * spacing);
  // Balanced: as many samples in the upper as in the lower hemisphere.
  const auto upper = std::count_if(dirs.begin(), dirs.end(), [](const Vec3& d) { return d.z() > 0; });
  EXPECT_EQ(upper, n / 2);
}

TEST(RefineDirections, AddsSamplesAroundAPlantedMaximum) {
  const auto dirs = sampleDirections(200);
  const Vec3 peak = Vec3(0.3, -0.5, 0.8).normalized();
  std::vector<double> score;
  for (const Vec3& d : dirs) score.push_back(d.dot(peak));  // unimodal: one local maximum
  DirectionOptions opt;
  const auto refined = refineDirections(dirs, score, opt);
  ASSERT_EQ(refined.size(), dirs.size() + opt.refineSamples);
  for (size_t i = 0; i < dirs.size(); ++i) EXPECT_EQ(refined[i], dirs[i]);
  const double spacing = std::sqrt(4.0 * M_PI / dirs.size());
  // The best sample is within a spacing of the peak; the new ones ring it.
  int best = static_cast<int>(std::max_element(score.begin(), score.end()) - score.begin());
  for (size_t i = dirs.size(); i < refined.size(); ++i) {
    EXPECT_NEAR(refined[i].norm(), 1.0, 1e-14);
    EXPECT_NEAR(angle(refined[i], dirs[best]), opt.refineRadius * spacing, 1e-9);
    EXPECT_LT(angle(refined[i], peak), (1.0 + opt.refineRadius) * spacing);
  }
  EXPECT_EQ(refined, refineDirections(dirs, score, opt));
}

TEST(RefineDirections, BestMaximaFirstAndPlateausOnce) {
  const auto dirs = sampleDirections(300);
  const Vec3 a = Vec3(1, 0, 0), b = Vec3(-1, 0, 0);
  std::vector<double> score;
  for (const Vec3& d : dirs) score.push_back(std::max(d.dot(a), 0.9 * d.dot(b)));
  DirectionOptions opt;
  opt.refineMaxima = 1;
  auto refined = refineDirections(dirs, score, opt);
  ASSERT_EQ(refined.size(), dirs.size() + opt.refineSamples);
  for (size_t i = dirs.size(); i < refined.size(); ++i) EXPECT_GT(refined[i].dot(a), 0.95);
  opt.refineMaxima = 10;
  refined = refineDirections(dirs, score, opt);
  EXPECT_EQ(refined.size(), dirs.size() + 2 * opt.refineSamples);  // exactly the two planted maxima
  // A constant score is one plateau: one maximum (the lowest index).
  refined = refineDirections(dirs, std::vector<double>(dirs.size(), 1.0), opt);
  ASSERT_EQ(refined.size(), dirs.size() + opt.refineSamples);
  EXPECT_GT(refined.back().dot(dirs[0]), 0.98);
}

TEST(RefineDirections, RejectsMismatchedScores) {
  EXPECT_THROW(refineDirections(sampleDirections(10), std::vector<double>(9, 0.0)), InputError);
  DirectionOptions none;
  none.refineMaxima = 0;
  EXPECT_EQ(refineDirections(sampleDirections(10), std::vector<double>(10, 0.0), none).size(), 10u);
}

double total(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

TEST(LargestFrontComponentArea, HemisphereAndSphere) {
  const TriMesh hemi = test::makeHemisphere(8, 32);
  const MeshTopology ht = buildTopology(hemi);
  const auto ha = faceAreas(hemi);
  const std::vector<Vec3> dirs = {Vec3::UnitZ(), -Vec3::UnitZ(), Vec3::UnitX()};
  const auto hs = largestFrontComponentArea(hemi, ht, ha, faceNormals(hemi), dirs);
  EXPECT_NEAR(hs[0], total(ha), 1e-12);  // every face faces up
  EXPECT_EQ(hs[1], 0.0);
  EXPECT_GT(hs[2], 0.4 * total(ha));
  EXPECT_LT(hs[2], 0.6 * total(ha));

  const TriMesh sphere = test::makeSphere(24, 48);
  const auto sa = faceAreas(sphere);
  const auto many = sampleDirections(100);
  const auto ss = largestFrontComponentArea(sphere, buildTopology(sphere), sa, faceNormals(sphere), many);
  for (double s : ss) {
    EXPECT_GT(s, 0.4 * total(sa));
    EXPECT_LT(s, 0.6 * total(sa));
  }
}

// Antipodal pairs share one union-find pass: each score equals the one
// computed for its direction alone, also on a box whose faces are exactly
// tangent to the axis directions (those pairs are computed one by one).
TEST(LargestFrontComponentArea, OppositePairsScoreAsEachAlone) {
  const std::vector<Vec3> dirs = sampleSymmetricDirections(40);
  for (const TriMesh& m : {test::makeSphere(12, 24), test::makeBox(1.0, 0.6, 0.3, 2)}) {
    const MeshTopology topo = buildTopology(m);
    const auto areas = faceAreas(m);
    const auto normals = faceNormals(m);
    const auto all = largestFrontComponentArea(m, topo, areas, normals, dirs);
    for (size_t i = 0; i < dirs.size(); ++i)
      EXPECT_EQ(all[i], largestFrontComponentArea(m, topo, areas, normals, {dirs[i]})[0]) << "direction " << i;
  }
}

TEST(LargestFrontComponentArea, RealMeshIndependentOfThreads) {
  const auto path = test::sharedMesh("bimba.ply");
  if (!path) GTEST_SKIP() << "bimba.ply not found";
  const TriMesh mesh = loadMesh(*path).mesh;
  const MeshTopology topo = buildTopology(mesh);
  const auto dirs = sampleDirections(600);
  std::vector<double> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = largestFrontComponentArea(mesh, topo, faceAreas(mesh), faceNormals(mesh), dirs);
  }
  const auto t0 = std::chrono::steady_clock::now();
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = largestFrontComponentArea(mesh, topo, faceAreas(mesh), faceNormals(mesh), dirs);
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(one, two);
  const double area = total(faceAreas(mesh));
  for (double s : one) {
    EXPECT_GT(s, 0.0);
    EXPECT_LE(s, area * (1 + 1e-12));
  }
  const auto refined = refineDirections(dirs, one);
  EXPECT_GT(refined.size(), dirs.size());
  EXPECT_LE(refined.size(), dirs.size() + DirectionOptions().refineMaxima * DirectionOptions().refineSamples);
  std::printf("[ measure ] bimba %d faces, 600 directions, score on 2 threads: %.3f s; %zu refined directions\n",
              mesh.numFaces(), sec, refined.size());
}

}  // namespace
}  // namespace parting
