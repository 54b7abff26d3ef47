// (C4, Sec 3.2) fitting a point set into a cuboid with free rotation about d,
// and Sec 4.2's trimming of candidate sets to the build volume.
#include "core/build_volume.h"

#include "core/directions.h"
#include "core/errors.h"
#include "core/mesh_io.h"
#include "core/projection.h"
#include "tests/support.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

namespace parting {
namespace {

// Corners of a w x h rectangle centred at c in the z = z0 plane, rotated by `angle` about z.
std::vector<Vec3> rectangle(double w, double h, double angle, const Vec3& c = Vec3::Zero()) {
  std::vector<Vec3> pts;
  for (const auto& [x, y] : {std::pair{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}}) {
    const double px = x * w, py = y * h;
    pts.push_back(c + Vec3(px * std::cos(angle) - py * std::sin(angle), px * std::sin(angle) + py * std::cos(angle), 0));
  }
  return pts;
}

// Extents along X(angle), Y(angle), d as placeInBuildVolume defines them.
Vec3 extentsAt(const std::vector<Vec3>& pts, const Vec3& d, double angle) {
  const ProjectionFrame f = makeFrame(d);
  const Vec3 x = std::cos(angle) * f.u + std::sin(angle) * f.v, y = f.d.cross(x);
  Vec3 lo = Vec3::Constant(1e300), hi = -lo;
  for (const Vec3& p : pts) {
    const Vec3 q(x.dot(p), y.dot(p), f.d.dot(p));
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  return hi - lo;
}

TEST(FitsBuildVolume, RotatedRectangleFitsOnlyWhenTurnedBack) {
  const auto rect = rectangle(1.0, 0.2, 0.5);  // 1 x 0.2 turned by ~29 degrees
  const Vec3 aabb = extentsAt(rect, Vec3::UnitZ(), 0.0);
  ASSERT_GT(aabb.maxCoeff(), 0.9);
  ASSERT_GT(std::min(aabb.x(), aabb.y()), 0.6);  // unrotated, far more than 0.21 on either side
  const Vec3 size(1.01, 0.21, 1.0);
  const auto fit = placeInBuildVolume(rect, Vec3::UnitZ(), size);
  ASSERT_TRUE(fit.fits);
  const Vec3 e = extentsAt(rect, Vec3::UnitZ(), fit.angle);
  EXPECT_LE(e.x(), size.x() * (1 + 1e-9));
  EXPECT_LE(e.y(), size.y() * (1 + 1e-9));
  EXPECT_NEAR((e - fit.extent).norm(), 0.0, 1e-12);
  EXPECT_FALSE(fitsBuildVolume(rect, Vec3::UnitZ(), Vec3(0.99, 0.21, 1.0)));
  EXPECT_FALSE(fitsBuildVolume(rect, Vec3::UnitZ(), Vec3(1.01, 0.19, 1.0)));
  // Sides swapped: fits after a quarter turn (both X/Y assignments are tried).
  EXPECT_TRUE(fitsBuildVolume(rect, Vec3::UnitZ(), Vec3(0.21, 1.01, 1.0)));
  // Exactly the rectangle's size fits (within the relative tolerance).
  EXPECT_TRUE(fitsBuildVolume(rectangle(1.0, 0.2, 0.0), Vec3::UnitZ(), Vec3(1.0, 0.2, 0.0)));
}

TEST(FitsBuildVolume, StickFitsDiagonallyAndHeightAlongD) {
  const std::vector<Vec3> stick = {{0, 0, 0}, {1.3, 0, 0}};
  EXPECT_TRUE(fitsBuildVolume(stick, Vec3::UnitZ(), Vec3(1, 1, 0.1)));  // diagonal sqrt(2) > 1.3
  EXPECT_FALSE(fitsBuildVolume({{0, 0, 0}, {1.5, 0, 0}}, Vec3::UnitZ(), Vec3(1, 1, 1)));
  // Along d the height must fit size.z, whatever the rotation.
  EXPECT_FALSE(fitsBuildVolume(stick, Vec3::UnitX(), Vec3(5, 5, 1.2)));
  EXPECT_TRUE(fitsBuildVolume(stick, Vec3::UnitX(), Vec3(0.01, 0.01, 1.3)));
  EXPECT_TRUE(fitsBuildVolume({}, Vec3::UnitZ(), Vec3(0, 0, 0)));
  EXPECT_TRUE(fitsBuildVolume({{1, 2, 3}}, Vec3::UnitZ(), Vec3(0, 0, 0)));
}

TEST(FitsBuildVolume, NarrowDiagonalWindowIsFound) {
  // A stick that fits a square only within a hair of 45 degrees: both ends of
  // the feasible angle interval are caliper crossings, which round-off can put
  // just outside it (seen on igea's trimmed sets), so the search must not rely
  // on evaluating them exactly.
  const double length = 1.0, thick = 0.01;
  const double tight = (length + thick) / std::sqrt(2.0);
  int found = 0, total = 0;
  for (double margin : {1e-5, 1e-6, 1e-7}) {
    for (int k = 0; k < 24; ++k) {
      const double turn = 0.1 + k * 0.13;  // generic orientations of the stick in the plane
      const std::vector<Vec3> pts = rectangle(length, thick, turn);
      const double side = tight * (1.0 + margin);
      const BuildVolumePlacement p = placeInBuildVolume(pts, Vec3::UnitZ(), Vec3(side, side, 1.0), 0.0);
      ++total;
      if (!p.fits) continue;
      ++found;
      const Vec3 e = extentsAt(pts, Vec3::UnitZ(), p.angle);
      EXPECT_LE(e.x(), side * (1 + 1e-12));
      EXPECT_LE(e.y(), side * (1 + 1e-12));
    }
    // Just below the diagonal width nothing fits.
    const double below = tight * (1.0 - margin);
    EXPECT_FALSE(placeInBuildVolume(rectangle(length, thick, 0.3), Vec3::UnitZ(), Vec3(below, below, 1.0), 0.0).fits);
  }
  EXPECT_EQ(found, total);
}

TEST(FitsBuildVolume, AgreesWithDenseAngleSearch) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int fits = 0, total = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Vec3> pts;
    const int n = 3 + trial % 20;
    const double sx = 0.2 + 1.5 * std::abs(u(rng)), sy = 0.1 + 0.8 * std::abs(u(rng));
    for (int i = 0; i < n; ++i) pts.push_back({sx * u(rng), sy * u(rng), 0.1 * u(rng)});
    const Vec3 d = Vec3(0.3 * u(rng), 0.3 * u(rng), 1.0).normalized();
    const Vec3 size(1.0 + 0.5 * u(rng), 0.5 + 0.3 * u(rng), 1.0);
    const auto fit = placeInBuildVolume(pts, d, size);
    bool dense = false;  // strictly inside at some sampled angle
    for (int k = 0; k < 20000 && !dense; ++k) {
      const Vec3 e = extentsAt(pts, d, M_PI * k / 20000);
      dense = e.x() < size.x() * (1 - 1e-6) && e.y() < size.y() * (1 - 1e-6);
    }
    if (dense) EXPECT_TRUE(fit.fits) << "trial " << trial;
    if (fit.fits) {
      const Vec3 e = extentsAt(pts, d, fit.angle);
      EXPECT_LE(e.x(), size.x() * (1 + 1e-8)) << "trial " << trial;
      EXPECT_LE(e.y(), size.y() * (1 + 1e-8)) << "trial " << trial;
    }
    fits += fit.fits, ++total;
  }
  EXPECT_GT(fits, total / 10);  // the trials exercise both outcomes
  EXPECT_LT(fits, total * 9 / 10);
}

// 3 x 1 x 1 box in unit-cube units, sides subdivided into s x s cells.
TriMesh longBox(int s) {
  TriMesh m = test::makeBox(1.0, 1.0 / 3.0, 1.0 / 3.0, s);
  return m;
}

CandidateSet wholeSetFor(const TriMesh& mesh, const Vec3& d) {
  CandidateSet s;
  s.direction = d;
  for (int f = 0; f < mesh.numFaces(); ++f)
    if (satisfiesC1(mesh, f, d)) {
      s.faces.push_back(f);
      s.flags.push_back(0);
      s.area += faceArea(mesh, f);
    }
  return s;
}

void expectAllFit(const TriMesh& mesh, const std::vector<CandidateSet>& sets, const Vec3& size) {
  for (size_t i = 0; i < sets.size(); ++i) {
    ASSERT_FALSE(sets[i].faces.empty());
    EXPECT_TRUE(fitsBuildVolume(faceSetVertices(mesh, sets[i].faces), sets[i].direction, size)) << "set " << i;
    EXPECT_TRUE(std::is_sorted(sets[i].faces.begin(), sets[i].faces.end()));
    EXPECT_EQ(sets[i].faces.size(), sets[i].flags.size());
  }
}

TEST(TrimToBuildVolume, LongBoxKeepsTheLargestWindowAndCoversTheSet) {
  const TriMesh box = longBox(12);
  const MeshTopology topo = buildTopology(box);
  const Vec3 size(0.5, 0.5, 0.5);
  BuildVolumeOptions opt;
  opt.size = size;
  // +z: top and the four sides (d.n = 0 is front). Projection 1 x 1/3 does not fit 0.5 x 0.5.
  const CandidateSet up = wholeSetFor(box, Vec3::UnitZ());
  ASSERT_FALSE(fitsBuildVolume(faceSetVertices(box, up.faces), up.direction, size));
  const auto trimmed = trimToBuildVolume(box, topo, {up}, opt);
  ASSERT_GE(trimmed.size(), 2u);
  expectAllFit(box, trimmed, size);
  // The best window sits at an end: half of top and long sides plus an end cap.
  const double best = 3 * 0.5 / 3.0 + 1.0 / 9.0;
  EXPECT_NEAR(trimmed[0].area, best, 1e-9);
  // Coverage: the pieces partition the input set.
  std::vector<int> all;
  for (const auto& s : trimmed) all.insert(all.end(), s.faces.begin(), s.faces.end());
  std::sort(all.begin(), all.end());
  EXPECT_EQ(all, up.faces);
  // +x: the end cap and the sides are 1 long along d: trimmed along Z.
  const CandidateSet side = wholeSetFor(box, Vec3::UnitX());
  const auto alongD = trimToBuildVolume(box, topo, {side}, opt);
  ASSERT_GE(alongD.size(), 2u);
  expectAllFit(box, alongD, size);
  EXPECT_NEAR(alongD[0].area, 1.0 / 9.0 + 4 * 0.5 / 3.0, 1e-9);
}

TEST(TrimToBuildVolume, FittingSetsPassThroughAndBadSizesThrow) {
  const TriMesh box = longBox(6);
  const MeshTopology topo = buildTopology(box);
  std::vector<CandidateSet> sets;
  for (const Vec3& d : sampleDirections(20)) sets.push_back(wholeSetFor(box, d));
  BuildVolumeOptions roomy;
  roomy.size = Vec3(1.1, 1.1, 1.1);
  const auto same = trimToBuildVolume(box, topo, sets, roomy);
  ASSERT_EQ(same.size(), sets.size());
  for (size_t i = 0; i < sets.size(); ++i) EXPECT_EQ(same[i].faces, sets[i].faces);
  EXPECT_EQ(trimToBuildVolume(box, topo, sets).size(), sets.size());  // unlimited by default
  BuildVolumeOptions bad;
  bad.size = Vec3(0.5, 0.0, 0.5);
  EXPECT_THROW(trimToBuildVolume(box, topo, sets, bad), InputError);
}

TEST(TrimToBuildVolume, EveryPieceFitsForManyDirections) {
  const TriMesh box = longBox(12);
  const MeshTopology topo = buildTopology(box);
  std::vector<CandidateSet> sets;
  for (const Vec3& d : sampleDirections(40)) sets.push_back(wholeSetFor(box, d));
  BuildVolumeOptions opt;
  opt.size = Vec3(0.45, 0.3, 0.35);
  const auto trimmed = trimToBuildVolume(box, topo, sets, opt);
  EXPECT_GT(trimmed.size(), sets.size());
  expectAllFit(box, trimmed, opt.size);
  double in = 0, out = 0;
  for (const auto& s : sets) in += s.area;
  for (const auto& s : trimmed) out += s.area;
  EXPECT_NEAR(in, out, 1e-9);  // no face lost (all faces are small enough to fit)
}

TEST(TrimToBuildVolume, RealMesh) {
  const auto path = test::sharedMesh("bimba.ply");
  if (!path) GTEST_SKIP() << "bimba.ply not found";
  const TriMesh raw = loadMesh(*path).mesh;
  const TriMesh mesh = transformed(raw, unitCubeTransform(raw));
  const MeshTopology topo = buildTopology(mesh);
  const auto sets = buildCandidateSets(mesh, topo, sampleDirections(100));
  BuildVolumeOptions opt;
  opt.size = Vec3(0.5, 0.4, 0.3);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<CandidateSet> trimmed;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    trimmed = trimToBuildVolume(mesh, topo, sets, opt);
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  expectAllFit(mesh, trimmed, opt.size);
  std::vector<char> before(mesh.numFaces(), 0), after(mesh.numFaces(), 0);
  for (const auto& s : sets)
    for (int f : s.faces) before[f] = 1;
  for (const auto& s : trimmed)
    for (int f : s.faces) after[f] = 1;
  EXPECT_EQ(before, after);  // every face keeps a label
  std::printf("[ measure ] bimba %d faces: %zu sets -> %zu trimmed to 0.5 x 0.4 x 0.3 in %.3f s (2 threads)\n",
              mesh.numFaces(), sets.size(), trimmed.size(), sec);
}

}  // namespace
}  // namespace parting
