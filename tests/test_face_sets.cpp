// Sec 4 / 4.1: candidate face sets with the gamma relaxation, the exact (C1)
// test and deduplication. A naive reference (one BFS over the complement per
// set, O(k n) per direction) checks the linear-time articulation algorithm.
#include "core/face_sets.h"

#include "core/directions.h"
#include "core/mesh_io.h"
#include "tests/support.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

namespace parting {
namespace {

double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

// Reference: Sec 4.1 literally, per set: BFS over F \ L_j, absorb small components.
std::vector<CandidateSet> naiveSets(const TriMesh& mesh, const MeshTopology& topo, const std::vector<Vec3>& dirs,
                                    double gamma) {
  const int nf = mesh.numFaces();
  std::vector<CandidateSet> out;
  for (const Vec3& d0 : dirs) {
    const Vec3 d = d0.normalized();
    std::vector<char> front(nf);
    for (int f = 0; f < nf; ++f) front[f] = satisfiesC1(mesh, f, d);
    int k = 0;
    const std::vector<int> comp = faceComponents(topo, front, &k);
    for (int j = 0; j < k; ++j) {
      std::vector<char> inL(nf), complement(nf);
      for (int f = 0; f < nf; ++f) inL[f] = comp[f] == j, complement[f] = comp[f] != j;
      int m = 0;
      const std::vector<int> cc = faceComponents(topo, complement, &m);
      std::vector<double> proj(m, 0.0);
      std::vector<char> adjacent(m, 0);
      for (int f = 0; f < nf; ++f) {
        if (cc[f] < 0) continue;
        proj[cc[f]] += 0.5 * std::abs(d.dot(faceAreaVector(mesh, f)));
        for (int g : topo.faceNeighbors[f])
          if (g >= 0 && inL[g]) adjacent[cc[f]] = 1;
      }
      CandidateSet s;
      s.direction = d;
      for (int f = 0; f < nf; ++f) {
        const bool absorbed = cc[f] >= 0 && adjacent[cc[f]] && proj[cc[f]] < gamma;
        if (!inL[f] && !absorbed) continue;
        s.faces.push_back(f);
        s.flags.push_back(inL[f] || front[f] ? 0 : kFlipped);
        s.area += faceArea(mesh, f);
      }
      out.push_back(std::move(s));
    }
  }
  return out;
}

// Flat n x n grid on [0,1]^2 facing +z.
TriMesh makeGrid(int n) {
  TriMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.V.push_back({double(i) / n, double(j) / n, 0.0});
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.F.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.F.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

// Reverses the winding of the grid faces in cells [i0, i1) x [j0, j1): they
// face -z, an exactly known "dent" of projected area (i1-i0)(j1-j0)/n^2.
void flipCells(TriMesh& m, int n, int i0, int i1, int j0, int j1, std::vector<int>* flipped = nullptr) {
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i)
      for (int t = 0; t < 2; ++t) {
        const int f = 2 * (j * n + i) + t;
        std::swap(m.F[f][1], m.F[f][2]);
        if (flipped) flipped->push_back(f);
      }
}

// Unit-cube sphere with radially jittered vertices: many small components.
TriMesh noisySphere(int rings, int segments, double jitter, unsigned seed) {
  TriMesh m = test::makeSphere(rings, segments, 0.5);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  for (Vec3& p : m.V) p *= 1.0 + u(rng);
  return m;
}

void expectSameSets(const std::vector<CandidateSet>& a, const std::vector<CandidateSet>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].faces, b[i].faces) << "set " << i;
    EXPECT_EQ(a[i].flags, b[i].flags) << "set " << i;
    EXPECT_NEAR(a[i].area, b[i].area, 1e-12) << "set " << i;
    EXPECT_EQ(a[i].direction, b[i].direction) << "set " << i;
  }
}

int countFlag(const std::vector<CandidateSet>& sets, uint8_t flag) {
  int n = 0;
  for (const auto& s : sets)
    for (uint8_t f : s.flags) n += (f & flag) != 0;
  return n;
}

TEST(SatisfiesC1, ExactOnTangentFaces) {
  TriMesh m;
  // Edge a-b is parallel to z, so with d = +z the triple product is exactly 0.
  m.V = {{0.1, 0.2, 0.3}, {0.1, 0.2, 0.7}, {0.35, 0.9, 0.1}};
  m.F = {{0, 1, 2}, {0, 2, 1}};
  EXPECT_TRUE(satisfiesC1(m, 0, Vec3::UnitZ()));
  EXPECT_TRUE(satisfiesC1(m, 1, Vec3::UnitZ()));
  // A tilt far below the double filter's resolution still decides the sign:
  // d.((b-a)x(c-a)) = -0.4 * 0.7 * 1e-30 for face 0.
  const Vec3 tilt(1e-30, 0.0, 1.0);
  EXPECT_FALSE(satisfiesC1(m, 0, tilt));
  EXPECT_TRUE(satisfiesC1(m, 1, tilt));
  const FrontFaceTest test(m);
  EXPECT_FALSE(test(0, tilt));
  EXPECT_TRUE(test(1, tilt));
  EXPECT_TRUE(test(0, Vec3::UnitZ()));
  // Degenerate faces face everywhere.
  m.V.push_back({0.1, 0.2, 0.3});
  m.F.push_back({0, 3, 2});
  EXPECT_TRUE(satisfiesC1(m, 2, -Vec3::UnitX()));
}

TEST(SatisfiesC1, FilterAgreesWithExactOnRandomFaces) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  TriMesh m;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 a(u(rng), u(rng), u(rng));
    // Nearly tangent to z: a vertical sliver plus noise at the last bits.
    const Vec3 b = a + Vec3(0, 0, 0.3), c = a + Vec3(0.2, 0.1, u(rng)) * (1 + 1e-15 * (u(rng) - 0.5));
    m.V.insert(m.V.end(), {a, b, c});
    m.F.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  }
  const FrontFaceTest test(m);
  for (const Vec3& d : sampleDirections(50))
    for (int f = 0; f < m.numFaces(); ++f) ASSERT_EQ(test(f, d), satisfiesC1(m, f, d)) << f;
  for (int f = 0; f < m.numFaces(); ++f) ASSERT_EQ(test(f, Vec3::UnitZ()), satisfiesC1(m, f, Vec3::UnitZ()));
}

TEST(CandidateSets, HemisphereUpIsOneSetWithAllFaces) {
  const TriMesh hemi = test::makeHemisphere(8, 32, 0.5);
  const auto sets = buildCandidateSets(hemi, buildTopology(hemi), {Vec3::UnitZ()});
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(static_cast<int>(sets[0].faces.size()), hemi.numFaces());
  EXPECT_EQ(countFlag(sets, kFlipped), 0);
  EXPECT_NEAR(sets[0].area, sum(faceAreas(hemi)), 1e-12);
  EXPECT_TRUE(std::is_sorted(sets[0].faces.begin(), sets[0].faces.end()));
}

TEST(CandidateSets, SphereSetsAreCapsNotEverything) {
  const TriMesh sphere = test::makeSphere(16, 32, 0.5);
  const MeshTopology topo = buildTopology(sphere);
  const double area = sum(faceAreas(sphere));
  const auto sets = buildCandidateSets(sphere, topo, sampleDirections(60));
  ASSERT_FALSE(sets.empty());
  for (const auto& s : sets) {
    EXPECT_LT(static_cast<int>(s.faces.size()), sphere.numFaces());
    EXPECT_GT(s.area, 0.35 * area);  // a hemisphere cap, give or take the tangent band
    EXPECT_LT(s.area, 0.65 * area);
    EXPECT_EQ(countFlag({s}, kFlipped), 0);  // the other half projects to pi/4 > gamma
  }
  // Every face is in some set.
  std::vector<char> covered(sphere.numFaces(), 0);
  for (const auto& s : sets)
    for (int f : s.faces) covered[f] = 1;
  EXPECT_EQ(std::count(covered.begin(), covered.end(), 1), sphere.numFaces());
  // A gamma above the back half's projected area (pi r^2 = 0.785) absorbs it, flipped.
  FaceSetOptions huge;
  huge.gamma = 1.0;
  const auto all = buildCandidateSets(sphere, topo, {Vec3::UnitZ()}, huge);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(static_cast<int>(all[0].faces.size()), sphere.numFaces());
  for (size_t i = 0; i < all[0].faces.size(); ++i)
    EXPECT_EQ(all[0].flags[i] == kFlipped, !satisfiesC1(sphere, all[0].faces[i], Vec3::UnitZ()));
}

TEST(CandidateSets, GammaAbsorbsASmallDentAsFlipped) {
  const int n = 20;
  TriMesh grid = makeGrid(n);
  std::vector<int> dent;
  flipCells(grid, n, 8, 11, 9, 11, &dent);  // 3 x 2 cells: projected area 6/400
  std::sort(dent.begin(), dent.end());
  const double dentArea = 6.0 / (n * n);
  const MeshTopology topo = buildTopology(grid);
  FaceSetOptions above, below;
  above.gamma = dentArea * 1.01;
  below.gamma = dentArea * 0.99;
  const auto big = buildCandidateSets(grid, topo, {Vec3::UnitZ()}, above);
  ASSERT_EQ(big.size(), 1u);
  EXPECT_EQ(static_cast<int>(big[0].faces.size()), grid.numFaces());
  std::vector<int> flagged;
  for (size_t i = 0; i < big[0].faces.size(); ++i)
    if (big[0].flags[i] & kFlipped) flagged.push_back(big[0].faces[i]);
  EXPECT_EQ(flagged, dent);
  const auto small = buildCandidateSets(grid, topo, {Vec3::UnitZ()}, below);
  ASSERT_EQ(small.size(), 1u);
  EXPECT_EQ(small[0].faces.size(), grid.F.size() - dent.size());
  EXPECT_EQ(countFlag(small, kFlipped), 0);
  for (int f : dent) EXPECT_FALSE(std::binary_search(small[0].faces.begin(), small[0].faces.end(), f));
  // Seen from -z the dent is its own set, and the rest (area 394/400) stays out.
  const auto down = buildCandidateSets(grid, topo, {-Vec3::UnitZ()}, above);
  ASSERT_EQ(down.size(), 1u);
  EXPECT_EQ(down[0].faces, dent);
}

TEST(CandidateSets, IslandInAnAbsorbedHoleIsTakenWithoutFlag) {
  // A ring of flipped cells around a front island: the complement of the outer
  // set is ring + island (one component); the island's faces satisfy (C1).
  const int n = 20;
  TriMesh grid = makeGrid(n);
  std::vector<int> ring;
  flipCells(grid, n, 6, 11, 6, 7, &ring);
  flipCells(grid, n, 6, 11, 10, 11, &ring);
  flipCells(grid, n, 6, 7, 7, 10, &ring);
  flipCells(grid, n, 10, 11, 7, 10, &ring);
  const MeshTopology topo = buildTopology(grid);
  FaceSetOptions opt;
  opt.gamma = 26.0 / (n * n);  // ring 16 cells + island 9 cells = 25 cells of projected area
  opt.deduplicate = false;
  const auto sets = buildCandidateSets(grid, topo, {Vec3::UnitZ()}, opt);
  ASSERT_EQ(sets.size(), 2u);  // outer front part, island
  EXPECT_EQ(static_cast<int>(sets[0].faces.size()), grid.numFaces());
  EXPECT_EQ(countFlag({sets[0]}, kFlipped), static_cast<int>(ring.size()));
  EXPECT_EQ(sets[1].faces.size(), 18u);  // island only: its complement is everything else
  EXPECT_EQ(countFlag({sets[1]}, kFlipped), 0);
  expectSameSets(sets, naiveSets(grid, topo, {Vec3::UnitZ()}, opt.gamma));
}

TEST(CandidateSets, MatchesNaiveReferenceOnNoisyMeshes) {
  for (unsigned seed : {1u, 2u}) {
    const TriMesh m = noisySphere(14, 28, 0.08, seed);
    const MeshTopology topo = buildTopology(m);
    const auto dirs = sampleDirections(24);
    for (double gamma : {0.0, 0.002, 0.02, 0.3, 1.0}) {
      FaceSetOptions opt;
      opt.gamma = gamma;
      opt.deduplicate = false;
      SCOPED_TRACE("seed " + std::to_string(seed) + " gamma " + std::to_string(gamma));
      expectSameSets(buildCandidateSets(m, topo, dirs, opt), naiveSets(m, topo, dirs, gamma));
    }
  }
}

// d and -d share their components (setsForOpposite): the same sets as the
// naive reference, on antipodal pairs and on the axis directions, where a box
// has faces exactly tangent (those pairs are built one by one).
TEST(CandidateSets, OppositeDirectionsMatchTheNaiveReference) {
  const std::vector<Vec3> dirs = sampleSymmetricDirections(24);  // 12 pairs and the six axes
  const std::vector<int> opposite = oppositeDirections(dirs);
  ASSERT_EQ(std::count(opposite.begin(), opposite.end(), -1), 0);
  const TriMesh box = test::makeBox(1.0, 0.7, 0.4, 3);
  const TriMesh noisy = noisySphere(14, 28, 0.08, 3);
  for (const TriMesh* m : {&noisy, &box}) {
    const MeshTopology topo = buildTopology(*m);
    for (double gamma : {0.0, 0.02, 0.3}) {
      FaceSetOptions opt;
      opt.gamma = gamma;
      opt.deduplicate = false;
      SCOPED_TRACE((m == &box ? "box" : "noisy sphere") + std::string(" gamma ") + std::to_string(gamma));
      expectSameSets(buildCandidateSets(*m, topo, dirs, opt), naiveSets(*m, topo, dirs, gamma));
    }
  }
}

// With deduplication the kept direction depends on each set's smallest d.n,
// which -d takes from d's largest: sharing must not change which is kept.
TEST(CandidateSets, SharingOppositeWorkKeepsTheSameSetsOnARealMesh) {
  const auto path = test::sharedMesh("bimba.ply");
  if (!path) GTEST_SKIP() << "bimba.ply not found";
  const TriMesh raw = loadMesh(*path).mesh;
  const TriMesh mesh = transformed(raw, unitCubeTransform(raw));
  const MeshTopology topo = buildTopology(mesh);
  const std::vector<Vec3> dirs = sampleSymmetricDirections(200);
  FaceSetOptions shared, alone;
  alone.shareOpposite = false;
  const auto a = buildCandidateSets(mesh, topo, dirs, shared), b = buildCandidateSets(mesh, topo, dirs, alone);
  EXPECT_GT(a.size(), 100u);
  expectSameSets(a, b);
}

// The same on a known case: a slightly tilted direction sees the same cap of a
// sphere as the axis, and so does its opposite; the axis fits both caps best.
TEST(CandidateSets, SharingOppositeWorkKeepsTheBestFittingOppositeDirection) {
  const TriMesh sphere = test::makeSphere(8, 32, 0.5);
  const MeshTopology topo = buildTopology(sphere);
  const Vec3 tilted = Vec3(1e-3, 0, 1).normalized();
  const std::vector<Vec3> dirs = {tilted, Vec3::UnitZ(), -tilted, -Vec3::UnitZ()};
  ASSERT_EQ(oppositeDirections(dirs), (std::vector<int>{2, 3, 0, 1}));
  FaceSetOptions alone;
  alone.shareOpposite = false;
  const auto sets = buildCandidateSets(sphere, topo, dirs);
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].direction, Vec3::UnitZ());
  EXPECT_EQ(sets[1].direction, -Vec3::UnitZ());
  expectSameSets(sets, buildCandidateSets(sphere, topo, dirs, alone));
}

// The builder scores each direction as the refinement's own score function
// does, bit for bit (a symmetric mesh's near-ties decide the refined
// directions), and two add() calls give the sets of one call on all.
TEST(CandidateSetBuilder, ScoresAndSetsMatchTheOneCallPath) {
  const std::vector<Vec3> first = sampleSymmetricDirections(60), second = sampleDirections(9);
  std::vector<Vec3> all = first;
  all.insert(all.end(), second.begin(), second.end());
  for (const TriMesh& m : {test::makeSphere(16, 32), noisySphere(14, 28, 0.08, 4)}) {
    const MeshTopology topo = buildTopology(m);
    CandidateSetBuilder builder(m, topo);
    const std::vector<double> score = builder.add(first);
    EXPECT_EQ(score, largestFrontComponentArea(m, topo, faceAreas(m), faceNormals(m), first));
    EXPECT_EQ(builder.add(second).size(), second.size());
    expectSameSets(builder.finish(), buildCandidateSets(m, topo, all));
    EXPECT_TRUE(builder.finish().empty());
  }
}

TEST(OppositeDirections, PairsEachDirectionOnceAndSkipsNonFinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Vec3> dirs = {Vec3(0, 0, 1), Vec3(0.6, 0, 0.8), Vec3(0, 0, -1), Vec3(0, 0, -1),
                                  Vec3(-0.6, -0.0, -0.8), Vec3(nan, 0, 0), Vec3(1, 0, 0)};
  const std::vector<int> opposite = oppositeDirections(dirs);
  ASSERT_EQ(opposite.size(), dirs.size());
  EXPECT_EQ(opposite[0] == 2 || opposite[0] == 3, true);  // -(0, 0, 1) has -0.0 where (0, 0, -1) has 0.0
  EXPECT_EQ(opposite[opposite[0]], 0);
  EXPECT_EQ(opposite[2] + opposite[3], 0 - 1);  // the duplicate of -z stays alone
  EXPECT_EQ(opposite[1], 4);
  EXPECT_EQ(opposite[4], 1);
  EXPECT_EQ(opposite[5], -1);
  EXPECT_EQ(opposite[6], -1);
}

TEST(CandidateSets, DeduplicationKeepsTheBestFittingDirection) {
  const TriMesh hemi = test::makeHemisphere(8, 32, 0.5);
  const MeshTopology topo = buildTopology(hemi);
  const Vec3 tilted = Vec3(1e-3, 0, 1).normalized();  // still sees every face
  FaceSetOptions keepAll;
  keepAll.deduplicate = false;
  EXPECT_EQ(buildCandidateSets(hemi, topo, {tilted, Vec3::UnitZ()}, keepAll).size(), 2u);
  const auto sets = buildCandidateSets(hemi, topo, {tilted, Vec3::UnitZ()});
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].direction, Vec3::UnitZ());  // larger smallest d.n
  // Identical lists only: sets that differ in one face both stay.
  const auto sphereSets = buildCandidateSets(test::makeSphere(12, 24, 0.5), buildTopology(test::makeSphere(12, 24, 0.5)),
                                             sampleDirections(40), keepAll);
  const auto unique = buildCandidateSets(test::makeSphere(12, 24, 0.5), buildTopology(test::makeSphere(12, 24, 0.5)),
                                         sampleDirections(40));
  EXPECT_LE(unique.size(), sphereSets.size());
  for (size_t i = 0; i < unique.size(); ++i)
    for (size_t j = i + 1; j < unique.size(); ++j) EXPECT_NE(unique[i].faces, unique[j].faces);
  for (const auto& s : sphereSets)
    EXPECT_TRUE(std::any_of(unique.begin(), unique.end(), [&](const CandidateSet& u) { return u.faces == s.faces; }));
}

TEST(CandidateSets, CancelThrows) {
  const TriMesh m = test::makeSphere(16, 32, 0.5);
  std::atomic<bool> cancel{true};
  Progress progress;
  progress.cancel = &cancel;
  EXPECT_THROW(buildCandidateSets(m, buildTopology(m), sampleDirections(10), {}, progress), Cancelled);
}

// Invariants every candidate set must satisfy.
void expectValidSets(const TriMesh& mesh, const MeshTopology& topo, const std::vector<CandidateSet>& sets) {
  const auto areas = faceAreas(mesh);
  std::vector<char> in(mesh.numFaces(), 0), covered(mesh.numFaces(), 0);
  for (const auto& s : sets) {
    ASSERT_EQ(s.faces.size(), s.flags.size());
    ASSERT_TRUE(std::is_sorted(s.faces.begin(), s.faces.end()));
    ASSERT_TRUE(std::adjacent_find(s.faces.begin(), s.faces.end()) == s.faces.end());
    double area = 0;
    for (size_t i = 0; i < s.faces.size(); ++i) {
      const int f = s.faces[i];
      area += areas[f];
      in[f] = 1;
      covered[f] = 1;
      ASSERT_EQ((s.flags[i] & kFlipped) != 0, !satisfiesC1(mesh, f, s.direction)) << "face " << f;
    }
    EXPECT_NEAR(area, s.area, 1e-9 * (1 + area));
    int components = 0;
    faceComponents(topo, in, &components);
    EXPECT_EQ(components, 1);
    for (int f : s.faces) in[f] = 0;
  }
  EXPECT_EQ(std::count(covered.begin(), covered.end(), 1), mesh.numFaces());
}

TEST(CandidateSets, BimbaGammaZeroVersusDefault) {
  const auto path = test::sharedMesh("bimba.ply");
  if (!path) GTEST_SKIP() << "bimba.ply not found";
  const TriMesh raw = loadMesh(*path).mesh;
  const TriMesh mesh = transformed(raw, unitCubeTransform(raw));
  const MeshTopology topo = buildTopology(mesh);
  const auto dirs = sampleDirections(600);
  FaceSetOptions zero, paper;
  zero.gamma = 0.0;
  paper.gamma = 0.05;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<CandidateSet> s0, s5, s5one;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    s0 = buildCandidateSets(mesh, topo, dirs, zero);
    s5 = buildCandidateSets(mesh, topo, dirs, paper);
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 2;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    s5one = buildCandidateSets(mesh, topo, dirs, paper);
  }
  expectSameSets(s5, s5one);  // independent of the thread count
  EXPECT_EQ(countFlag(s0, kFlipped), 0);
  EXPECT_GT(countFlag(s5, kFlipped), 0);
  size_t entries0 = 0, entries5 = 0;
  for (const auto& s : s0) entries0 += s.faces.size();
  for (const auto& s : s5) entries5 += s.faces.size();
  EXPECT_GT(entries5, entries0);  // absorption only adds faces to sets
  expectValidSets(mesh, topo, s0);
  expectValidSets(mesh, topo, s5);
  std::printf("[ measure ] bimba %d faces, 600 dirs, 2 threads: %.3f s per run; gamma 0: %zu sets, %zu entries; "
              "gamma 0.05: %zu sets, %zu entries, %d flipped\n",
              mesh.numFaces(), sec, s0.size(), entries0, s5.size(), entries5, countFlag(s5, kFlipped));
}

}  // namespace
}  // namespace parting
