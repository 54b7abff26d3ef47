#include "core/arap_deform.h"
#include "core/errors.h"
#include "core/mesh_io.h"
#include "core/mesh_topology.h"
#include "tests/support.h"

// The benchmark's reference (serial, SVD rotations) has no library target of
// its own; compiling it into this test keeps it checked against deformParts.
#include "bench/reference_arap.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <random>

using namespace parting;

namespace {

double rotationError(const Eigen::Matrix3d& R) {
  return std::max((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), std::abs(R.determinant() - 1.0));
}

Eigen::Matrix3d randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}

// S = U diag(s) V^T with random rotations U, V (and a reflection when asked).
Eigen::Matrix3d matrixWithSingularValues(std::mt19937& rng, const Vec3& s, bool reflect) {
  Eigen::Matrix3d U = randomRotation(rng);
  if (reflect) U.col(2) = -U.col(2);
  return U * s.asDiagonal() * randomRotation(rng).transpose();
}

// A regular grid on [0,1]^2 (two triangles per cell, CCW seen from +z) whose
// vertices are moved by `warp`.
template <class Warp>
TriMesh makeGrid(int n, Warp warp) {
  TriMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.V.push_back(warp(double(i) / n, double(j) / n));
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.F.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.F.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

// A bump that leans over in +x (x is pushed by a Gaussian): where the push
// grows faster than x the faces fold back and face -z (violate (C1) for +z).
TriMesh makeLeaningBump(int n, double push = 0.2, double height = 0.2, double sigma = 0.15) {
  return makeGrid(n, [=](double x, double y) {
    const double g = std::exp(-((x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5)) / (sigma * sigma));
    return Vec3(x + push * g, y, height * g);
  });
}

int countViolating(const TriMesh& m, const std::vector<Vec3>& V, const std::vector<int>& facePart,
                   const std::vector<Vec3>& dirs) {
  TriMesh after = m;
  after.V = V;
  int count = 0;
  for (int f = 0; f < m.numFaces(); ++f) count += violatesC1(dirs[facePart[f]].normalized(), faceAreaVector(after, f));
  return count;
}

double maxDifference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

}  // namespace

TEST(ArapRotation, ClosestRotationMatchesSvdOnRandomMatrices) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::Matrix3d S;
    for (int i = 0; i < 9; ++i) S(i) = u(rng);
    const Eigen::Matrix3d R = closestRotation(S);
    EXPECT_LT(rotationError(R), 1e-12);
    EXPECT_LT((R - referenceClosestRotation(S)).norm(), 1e-9) << S;
  }
}

TEST(ArapRotation, ClosestRotationHandlesReflectionsAndNearSingularMatrices) {
  std::mt19937 rng(11);
  const Vec3 spectra[] = {{3, 2, 1}, {1, 0.5, 1e-9}, {1, 0.3, 0}, {2, 1, 0.9}, {1, 1e-3, 1e-10}};
  for (const Vec3& s : spectra)
    for (const bool reflect : {false, true})
      for (int trial = 0; trial < 200; ++trial) {
        const Eigen::Matrix3d S = matrixWithSingularValues(rng, s, reflect);
        const Eigen::Matrix3d R = closestRotation(S);
        ASSERT_LT(rotationError(R), 1e-12);
        // det +1 always; for det S < 0 the smallest singular direction flips.
        EXPECT_LT((R - referenceClosestRotation(S)).norm(), 1e-6) << "s=" << s.transpose() << " reflect=" << reflect;
      }
  EXPECT_TRUE(closestRotation(Eigen::Matrix3d::Zero()).isIdentity(0.0));
}

TEST(ArapRotation, TriangleClosedFormMatchesSvdIncludingInvertedTriangles) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int inverted = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const Vec3 v0(u(rng), u(rng), u(rng)), v1(u(rng), u(rng), u(rng)), v2(u(rng), u(rng), u(rng));
    const ArapTriangle rest = makeArapTriangle(v0, v1, v2);
    // Deformed: a random rotation of a random affine distortion (sometimes a
    // reflection, i.e. an inverted triangle) of the rest triangle.
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    for (int i = 0; i < 9; ++i) A(i) += 0.6 * u(rng);
    if (trial % 2) A.row(0) = -A.row(0);
    const Eigen::Matrix3d Q = randomRotation(rng) * A;
    const Vec3 p0 = Q * v0, p1 = Q * v1 + 0.1 * Vec3(u(rng), u(rng), u(rng)), p2 = Q * v2;
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    const Vec3 v[3] = {v0, v1, v2}, p[3] = {p0, p1, p2};
    for (int k = 0; k < 3; ++k) S += rest.w[k] * (p[(k + 1) % 3] - p[k]) * (v[(k + 1) % 3] - v[k]).transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(S);
    const Vec3 sv = svd.singularValues();
    if (sv[1] < 1e-6 * sv[0]) continue;  // rank 1: the rotation is not unique
    const Eigen::Matrix3d R = bestTriangleRotation(rest, p0, p1, p2);
    ASSERT_LT(rotationError(R), 1e-12);
    EXPECT_LT((R - referenceClosestRotation(S)).norm(), 1e-8 * sv[0] / sv[1]) << "trial " << trial;
    inverted += (p1 - p0).cross(p2 - p0).dot(Q * (v1 - v0).cross(v2 - v0)) < 0;
  }
  EXPECT_GT(inverted, 100);  // the reflection case was exercised
}

TEST(ArapRotation, UndeformedTriangleGivesIdentity) {
  const Vec3 v0(0.1, 0.2, 0.3), v1(1.0, 0.1, 0.2), v2(0.4, 0.9, -0.1);
  const ArapTriangle rest = makeArapTriangle(v0, v1, v2);
  EXPECT_LT((bestTriangleRotation(rest, v0, v1, v2) - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_LT((bestTriangleRotation(rest, R * v0, R * v1, R * v2) - R).norm(), 1e-14);
}

TEST(ArapRotation, ConstrainedRotationReachesTheMarginByTheShortestRotation) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  const double margin = 1e-3;
  int constrained = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 d = Vec3(g(rng), g(rng), g(rng)).normalized(), n = Vec3(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Matrix3d R = randomRotation(rng);
    const Eigen::Matrix3d Rc = constrainRotation(R, n, d, margin);
    ASSERT_LT(rotationError(Rc), 1e-12);
    const Vec3 before = R * n, after = Rc * n;
    if (d.dot(before) >= margin) {
      EXPECT_TRUE(Rc == R);
      continue;
    }
    ++constrained;
    EXPECT_NEAR(d.dot(after), margin, 1e-12);
    // Shortest: the extra rotation Rc R^T turns about an axis orthogonal to d
    // and n' by exactly the angle between n' and the cone d.x = margin.
    const Eigen::AngleAxisd q(Rc * R.transpose());
    EXPECT_NEAR(std::abs(q.axis().dot(d)), 0.0, 1e-9);
    EXPECT_NEAR(std::abs(q.axis().dot(before)), 0.0, 1e-9);
    EXPECT_NEAR(q.angle(), std::acos(d.dot(before)) - std::acos(margin), 1e-9);
  }
  EXPECT_GT(constrained, 500);
  // n' = -d exactly: any axis orthogonal to d works; the result still has d.n' = margin.
  const Vec3 d = Vec3::UnitZ();
  const Eigen::Matrix3d Rc = constrainRotation(Eigen::Matrix3d::Identity(), -d, d, margin);
  EXPECT_NEAR(d.dot(Rc * -d), margin, 1e-12);
}

TEST(ArapWeights, CotangentWeightsKnownAnswers) {
  // Equilateral: cot 60 deg / 2 on every edge.
  const Vec3 w = cotangentWeights({0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0});
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(w[k], 0.5 / std::sqrt(3.0), 1e-14);
  // Right angle at vertex 0: the hypotenuse (edge 1, opposite vertex 0) gets 0,
  // the legs get cot 45 / 2.
  const Vec3 r = cotangentWeights({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  EXPECT_NEAR(r[1], 0.0, 1e-15);
  EXPECT_NEAR(r[0], 0.5, 1e-14);
  EXPECT_NEAR(r[2], 0.5, 1e-14);
  // Obtuse at vertex 2: its negative cotangent is clamped to 0; a sliver's huge one to maxCotangent / 2.
  const Vec3 o = cotangentWeights({0, 0, 0}, {1, 0, 0}, {0.5, 0.1, 0});
  EXPECT_EQ(o[0], 0.0);
  const Vec3 s = cotangentWeights({0, 0, 0}, {1, 0, 0}, {0.5, 1e-9, 0}, 1e3);
  EXPECT_EQ(s[1], 500.0);
  EXPECT_EQ(s[2], 500.0);
}

TEST(ArapDeform, NothingMovesWithoutViolations) {
  const TriMesh h = test::makeHemisphere(8, 32);
  const MeshTopology topo = buildTopology(h);
  const std::vector<int> facePart(h.numFaces(), 0);
  const ArapResult r = deformParts(h, topo, facePart, {Vec3::UnitZ()}, {});
  EXPECT_EQ(r.violatingBefore, 0);
  EXPECT_EQ(r.violatingAfter, 0);
  EXPECT_EQ(r.deformedParts, 0);
  EXPECT_EQ(r.residual, 0.0);
  EXPECT_EQ(r.maxDisplacement, 0.0);
  for (int v = 0; v < h.numVertices(); ++v) EXPECT_TRUE(r.V[v] == h.V[v]);
}

TEST(ArapDeform, LeaningBumpIsStraightenedWithItsBorderFixed) {
  const TriMesh m = makeLeaningBump(40);
  const MeshTopology topo = buildTopology(m);
  const std::vector<int> facePart(m.numFaces(), 0);
  const ArapResult r = deformParts(m, topo, facePart, {Vec3::UnitZ()}, {});
  EXPECT_GT(r.violatingBefore, 20);
  EXPECT_LE(r.violatingAfter, 2);
  EXPECT_GT(r.residual, 0.0);
  EXPECT_EQ(r.deformedParts, 1);
  EXPECT_EQ(r.freeVertices, 39 * 39);
  for (int e = 0; e < topo.numEdges(); ++e)
    if (topo.isBoundaryEdge(e))
      for (const int v : topo.edgeVertices[e]) EXPECT_TRUE(r.V[v] == m.V[v]);
  EXPECT_GT(r.maxDisplacement, 1e-3);
  EXPECT_LT(r.maxDisplacement, 0.2);  // a local correction, not a collapse
  std::printf("leaning bump: violating %d -> %d, residual %.4g, max displacement %.4g\n", r.violatingBefore,
              r.violatingAfter, r.residual, r.maxDisplacement);
}

TEST(ArapDeform, TargetCorrectionBeatsThePlainConstrainedRotation) {
  const TriMesh m = makeLeaningBump(40);
  const MeshTopology topo = buildTopology(m);
  const std::vector<int> facePart(m.numFaces(), 0);
  ArapOptions plain;
  plain.correction = 0.0;
  const ArapResult p = deformParts(m, topo, facePart, {Vec3::UnitZ()}, {}, plain);
  const ArapResult c = deformParts(m, topo, facePart, {Vec3::UnitZ()}, {});
  EXPECT_LT(p.violatingAfter, p.violatingBefore);
  EXPECT_LT(c.violatingAfter * 4, p.violatingAfter);
}

TEST(ArapDeform, MoreIterationsLowerTheViolation) {
  const TriMesh m = makeLeaningBump(30, 0.22);
  const MeshTopology topo = buildTopology(m);
  const std::vector<int> facePart(m.numFaces(), 0);
  ArapOptions one;
  one.iterations = 1;
  const ArapResult r1 = deformParts(m, topo, facePart, {Vec3::UnitZ()}, {}, one);
  const ArapResult r10 = deformParts(m, topo, facePart, {Vec3::UnitZ()}, {});
  EXPECT_LT(r1.violatingAfter, r1.violatingBefore);
  EXPECT_LE(r10.violatingAfter, r1.violatingAfter);
}

TEST(ArapDeform, PartsAreIndependentAndSharedVerticesStay) {
  // Two parts: the fold (direction +z) and a flat strip at y < 0.25 whose
  // tilted direction it still satisfies: the strip must not move at all.
  const TriMesh m = makeLeaningBump(40);
  const MeshTopology topo = buildTopology(m);
  std::vector<int> facePart(m.numFaces());
  for (int f = 0; f < m.numFaces(); ++f) {
    const Vec3 c = (m.V[m.F[f][0]] + m.V[m.F[f][1]] + m.V[m.F[f][2]]) / 3.0;
    facePart[f] = c.y() < 0.25 ? 1 : 0;  // part 1: a flat strip far from the bump
  }
  const ArapResult r = deformParts(m, topo, facePart, {Vec3::UnitZ(), Vec3(0.1, 0.0, 1.0)}, {});
  EXPECT_EQ(r.deformedParts, 1);
  for (int f = 0; f < m.numFaces(); ++f)
    if (facePart[f] == 1)
      for (const int v : m.F[f]) EXPECT_TRUE(r.V[v] == m.V[v]);
  EXPECT_LE(r.violatingAfter, 2);
}

TEST(ArapDeform, NoDeformationFacesKeepTheirVertices) {
  const TriMesh m = makeLeaningBump(40);
  const MeshTopology topo = buildTopology(m);
  const std::vector<int> facePart(m.numFaces(), 0);
  std::vector<uint8_t> noDeform(m.numFaces(), 0);
  for (int f = 0; f < m.numFaces(); f += 7) noDeform[f] = 1;
  const ArapResult r = deformParts(m, topo, facePart, {Vec3::UnitZ()}, noDeform);
  EXPECT_EQ(r.deformedParts, 1);
  for (int f = 0; f < m.numFaces(); ++f)
    if (noDeform[f])
      for (const int v : m.F[f]) EXPECT_TRUE(r.V[v] == m.V[v]);
}

TEST(ArapDeform, ClosedPartWithoutFixedVerticesIsPinnedAndStaysFinite) {
  const TriMesh s = test::makeSphere(12, 24);
  const MeshTopology topo = buildTopology(s);
  const std::vector<int> facePart(s.numFaces(), 0);
  const ArapResult r = deformParts(s, topo, facePart, {Vec3::UnitZ()}, {});
  EXPECT_EQ(r.deformedParts, 1);
  EXPECT_EQ(r.freeVertices, s.numVertices() - 1);
  EXPECT_TRUE(r.V[0] == s.V[0]);  // the smallest vertex is pinned
  for (const Vec3& p : r.V) EXPECT_TRUE(p.allFinite());
  EXPECT_TRUE(std::isfinite(r.residual));
}

TEST(ArapDeform, RejectsInconsistentInput) {
  const TriMesh m = makeLeaningBump(4);
  const MeshTopology topo = buildTopology(m);
  EXPECT_THROW(deformParts(m, topo, std::vector<int>(3, 0), {Vec3::UnitZ()}, {}), InputError);
  EXPECT_THROW(deformParts(m, topo, std::vector<int>(m.numFaces(), 1), {Vec3::UnitZ()}, {}), InputError);
  EXPECT_THROW(deformParts(m, topo, std::vector<int>(m.numFaces(), 0), {Vec3::Zero()}, {}), InputError);
  EXPECT_THROW(deformParts(m, topo, std::vector<int>(m.numFaces(), 0), {Vec3::UnitZ()}, std::vector<uint8_t>(2)),
               InputError);
}

TEST(ArapDeform, CancelFlagStopsTheStage) {
  const TriMesh m = makeLeaningBump(20);
  const MeshTopology topo = buildTopology(m);
  std::atomic<bool> cancel{true};
  Progress progress;
  progress.cancel = &cancel;
  EXPECT_THROW(deformParts(m, topo, std::vector<int>(m.numFaces(), 0), {Vec3::UnitZ()}, {}, {}, progress), Cancelled);
}

TEST(ArapDeform, ResultDoesNotDependOnTheThreadCount) {
  const TriMesh m = makeLeaningBump(60);
  const MeshTopology topo = buildTopology(m);
  std::vector<int> facePart(m.numFaces());
  for (int f = 0; f < m.numFaces(); ++f) facePart[f] = m.V[m.F[f][0]].x() < 0.5 ? 0 : 1;
  const std::vector<Vec3> dirs = {Vec3::UnitZ(), Vec3(0.05, 0, 1)};
  ArapResult one, many;
  {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = deformParts(m, topo, facePart, dirs, {});
  }
  many = deformParts(m, topo, facePart, dirs, {});
  EXPECT_GT(one.deformedParts, 0);
  EXPECT_EQ(one.residual, many.residual);
  for (int v = 0; v < m.numVertices(); ++v) ASSERT_TRUE(one.V[v] == many.V[v]) << v;
}

TEST(ArapReference, SvdReferenceAgreesOnTheBump) {
  const TriMesh m = makeLeaningBump(40);
  const MeshTopology topo = buildTopology(m);
  std::vector<int> facePart(m.numFaces());
  for (int f = 0; f < m.numFaces(); ++f) facePart[f] = m.V[m.F[f][0]].y() < 0.5 ? 0 : 1;
  const std::vector<Vec3> dirs = {Vec3::UnitZ(), Vec3(0.0, 0.1, 1.0)};
  std::vector<uint8_t> noDeform(m.numFaces(), 0);
  noDeform[123] = noDeform[2000] = 1;
  const ArapResult fast = deformParts(m, topo, facePart, dirs, noDeform);
  const ArapResult ref = referenceDeformParts(m, topo, facePart, dirs, noDeform);
  EXPECT_EQ(fast.violatingBefore, ref.violatingBefore);
  EXPECT_EQ(fast.violatingAfter, ref.violatingAfter);
  EXPECT_EQ(fast.deformedParts, ref.deformedParts);
  EXPECT_EQ(fast.freeVertices, ref.freeVertices);
  EXPECT_LT(maxDifference(fast.V, ref.V), 1e-9);
  EXPECT_NEAR(fast.residual, ref.residual, 1e-9 * std::max(1.0, ref.residual));
}

// A real scan: the bust split at mid height into a +z part above and a -z part
// below. The crude split leaves many faces violating near the cut and under
// overhangs; ARAP must reduce them and agree with the reference.
TEST(ArapDeform, RealMeshSplitAtMidHeight) {
  const auto path = test::sharedMesh("bimba.ply");
  if (!path) GTEST_SKIP() << "bimba.ply not found";
  const LoadedMesh loaded = loadMesh(*path);
  const TriMesh m = transformed(loaded.mesh, unitCubeTransform(loaded.mesh));
  const MeshTopology topo = buildTopology(m);
  const double mid = 0.5 * (boundingBox(m)[0].z() + boundingBox(m)[1].z());
  std::vector<int> facePart(m.numFaces());
  for (int f = 0; f < m.numFaces(); ++f)
    facePart[f] = (m.V[m.F[f][0]] + m.V[m.F[f][1]] + m.V[m.F[f][2]]).z() / 3.0 > mid ? 0 : 1;
  const std::vector<Vec3> dirs = {Vec3::UnitZ(), -Vec3::UnitZ()};
  const ArapResult fast = deformParts(m, topo, facePart, dirs, {});
  const ArapResult ref = referenceDeformParts(m, topo, facePart, dirs, {});
  std::printf("bimba: violating %d -> %d, residual %.4g, %d free vertices, %.3f s (reference %.3f s)\n",
              fast.violatingBefore, fast.violatingAfter, fast.residual, fast.freeVertices, fast.seconds, ref.seconds);
  EXPECT_GT(fast.violatingBefore, 0);
  EXPECT_LT(fast.violatingAfter, fast.violatingBefore);
  EXPECT_EQ(fast.violatingAfter, ref.violatingAfter);
  EXPECT_LT(maxDifference(fast.V, ref.V), 1e-6);
  EXPECT_NEAR(fast.residual, ref.residual, 1e-6 * std::max(1.0, ref.residual));
}
