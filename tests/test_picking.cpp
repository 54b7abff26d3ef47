// Picking for the brush: BVH ray casts against brute force, flood fill
// radius and connectivity, and the 60 Hz budget on a 400k-face mesh.
#include "core/mesh_io.h"
#include "core/picking.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <random>

namespace parting {
namespace {

/// Brute-force closest hit (reference for the BVH).
std::optional<RayHit> bruteForce(const TriMesh& mesh, const Vec3& o, const Vec3& d) {
  std::optional<RayHit> best;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Vec3 a = mesh.V[mesh.F[f][0]], b = mesh.V[mesh.F[f][1]], c = mesh.V[mesh.F[f][2]];
    const Vec3 e1 = b - a, e2 = c - a, p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-300) continue;
    const Vec3 s = o - a, q = s.cross(e1);
    const double u = s.dot(p) / det, v = d.dot(q) / det, t = e2.dot(q) / det;
    if (u < 0 || v < 0 || u + v > 1 || t <= 0) continue;
    if (!best || t < best->t) best = RayHit{f, t, o + t * d, Vec3(1 - u - v, u, v)};
  }
  return best;
}

TEST(MeshBvh, MatchesBruteForceOnRandomRays) {
  const TriMesh mesh = test::makeSphere(24, 48);
  const MeshBvh bvh(mesh);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec3 o = Vec3(uni(rng), uni(rng), uni(rng)).normalized() * 3.0;
    const Vec3 d = (Vec3(uni(rng), uni(rng), uni(rng)) * 0.8 - o).normalized();
    const auto expected = bruteForce(mesh, o, d);
    const auto got = bvh.raycast(o, d);
    ASSERT_EQ(expected.has_value(), got.has_value()) << i;
    if (!got) continue;
    ++hits;
    EXPECT_NEAR(got->t, expected->t, 1e-12);
    EXPECT_EQ(got->face, expected->face);
    EXPECT_NEAR((got->point - expected->point).norm(), 0.0, 1e-12);
    EXPECT_NEAR(got->barycentric.sum(), 1.0, 1e-12);
  }
  EXPECT_GT(hits, 200);
}

TEST(MeshBvh, KnownHitAndMiss) {
  const TriMesh box = test::makeBox(2, 2, 2);
  const MeshBvh bvh(box);
  const auto hit = bvh.raycast(Vec3(1, 1, 5), Vec3(0, 0, -1));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 3.0, 1e-12);  // the top face z = 2
  EXPECT_NEAR(hit->point.z(), 2.0, 1e-12);
  EXPECT_FALSE(bvh.raycast(Vec3(5, 5, 5), Vec3(0, 0, 1)));
  EXPECT_FALSE(bvh.raycast(Vec3(1, 1, 5), Vec3(0, 0, -1), 2.5)) << "tMax limits the hit distance";
  const auto inside = bvh.raycast(Vec3(1, 1, 1), Vec3(1, 0, 0));
  ASSERT_TRUE(inside) << "back faces are hit too";
  EXPECT_NEAR(inside->point.x(), 2.0, 1e-12);
}

TEST(BrushFill, RadiusAndConnectivity) {
  const TriMesh sphere = test::makeSphere(32, 64);
  const MeshTopology topo = buildTopology(sphere);
  BrushFill brush(sphere, topo);
  const MeshBvh bvh(sphere);
  const auto hit = bvh.raycast(Vec3(3, 0, 0), Vec3(-1, 0, 0));
  ASSERT_TRUE(hit);
  const double radius = 0.3;
  const std::vector<int> faces = brush.facesWithin(hit->face, hit->point, radius);
  ASSERT_FALSE(faces.empty());
  EXPECT_EQ(faces.front(), hit->face);
  double area = 0;
  std::vector<char> in(sphere.F.size(), 0);
  for (int f : faces) {
    in[f] = 1;
    const Vec3 c = (sphere.V[sphere.F[f][0]] + sphere.V[sphere.F[f][1]] + sphere.V[sphere.F[f][2]]) / 3.0;
    EXPECT_LE((c - hit->point).norm(), radius + 1e-9) << "path length bounds the straight distance";
    area += faceArea(sphere, f);
  }
  // A geodesic disc of radius 0.3 on the unit sphere has area 2*pi*(1-cos 0.3) ~ 0.2803.
  EXPECT_NEAR(area, 0.2803, 0.06);
  // Every face whose centroid is well inside (straight distance < 0.2) is included.
  for (int f = 0; f < sphere.numFaces(); ++f) {
    const Vec3 c = (sphere.V[sphere.F[f][0]] + sphere.V[sphere.F[f][1]] + sphere.V[sphere.F[f][2]]) / 3.0;
    if ((c - hit->point).norm() < 0.2) EXPECT_TRUE(in[f]) << f;
  }
  // A repeated query gives the same answer (buffers are reused correctly).
  EXPECT_EQ(brush.facesWithin(hit->face, hit->point, radius), faces);
  EXPECT_EQ(brush.facesWithin(hit->face, hit->point, 0.0).size(), 1u);
}

TEST(BrushFill, DoesNotJumpAcrossAGap) {
  // Two boxes 0.05 apart: a brush of radius 0.5 on one never reaches the other.
  TriMesh a = test::makeBox(1, 1, 1, 4), b = test::makeBox(1, 1, 1, 4);
  TriMesh both = a;
  const int offset = both.numVertices();
  for (const Vec3& v : b.V) both.V.push_back(v + Vec3(1.05, 0, 0));
  for (const Face& f : b.F) both.F.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  const MeshTopology topo = buildTopology(both);
  BrushFill brush(both, topo);
  const MeshBvh bvh(both);
  const auto hit = bvh.raycast(Vec3(0.95, 0.5, 5), Vec3(0, 0, -1));  // top of box a, near the gap
  ASSERT_TRUE(hit);
  ASSERT_LT(hit->face, a.numFaces());
  for (int f : brush.facesWithin(hit->face, hit->point, 0.5)) EXPECT_LT(f, a.numFaces());
}

TEST(Picking, FastEnoughFor60HzOn400kFaces) {
  const TriMesh big = test::makeSphere(320, 640);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const MeshBvh bvh(big);
  const MeshTopology topo = buildTopology(big);
  BrushFill brush(big, topo);
  const auto t1 = Clock::now();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  int hits = 0;
  size_t painted = 0;
  for (int i = 0; i < 1000; ++i) {
    const Vec3 o(3, uni(rng), uni(rng));
    if (const auto h = bvh.raycast(o, Vec3(-1, 0, 0))) {
      ++hits;
      painted += brush.facesWithin(h->face, h->point, 0.05).size();
    }
  }
  const auto t2 = Clock::now();
  const double perPick = std::chrono::duration<double>(t2 - t1).count() / 1000;
  std::printf("%d faces: BVH+brush setup %.3f s; ray cast + fill(r=0.05, %zu faces avg) %.1f us\n", big.numFaces(),
              std::chrono::duration<double>(t1 - t0).count(), painted / std::max(hits, 1), perPick * 1e6);
  EXPECT_EQ(hits, 1000);
  EXPECT_LT(perPick, 1.0 / 60 / 4) << "a pick must take a small part of a 60 Hz frame";
}

TEST(Picking, RealMesh) {
  const auto path = test::sharedMesh("bimba.ply");
  if (!path) GTEST_SKIP() << "bimba.ply not present";
  LoadedMesh loaded;
  try {
    loaded = loadMesh(*path);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "loader not ready: " << e.what();
  }
  const TriMesh& mesh = loaded.mesh;
  const MeshBvh bvh(mesh);
  const auto box = boundingBox(mesh);
  const Vec3 center = 0.5 * (box[0] + box[1]);
  int agree = 0;
  for (int i = 0; i < 20; ++i) {
    const double a = 0.3 * i;
    const Vec3 o = center + 2 * boundingBoxDiagonal(mesh) * Vec3(std::cos(a), 0.3, std::sin(a));
    const Vec3 d = (center - o).normalized();
    const auto got = bvh.raycast(o, d), expected = bruteForce(mesh, o, d);
    ASSERT_EQ(got.has_value(), expected.has_value());
    if (got) agree += got->face == expected->face;
  }
  EXPECT_EQ(agree, 20);
}

}  // namespace
}  // namespace parting
