// Timing of the constrained ARAP on a 400k-face mesh (Sec 7: "10 iterations of
// ARAP deformation amounts to 5 seconds" for the 200k-vertex lion vase; our
// target is <= 1.5 s on 2 cores) and agreement with the serial SVD reference.
#include "core/arap_deform.h"
#include "core/height_field_remesh.h"
#include "core/mesh_io.h"
#include "core/mesh_topology.h"
#include "tests/support.h"

// The benchmark's reference has no library target of its own.
#include "bench/reference_arap.cpp"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <map>

using namespace parting;

namespace {

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec + 1e-6 * u.ru_stime.tv_usec;
}

// 1-to-4 midpoint subdivision (shape unchanged, 4x the faces).
TriMesh subdivide(const TriMesh& m) {
  TriMesh out;
  out.V = m.V;
  std::map<std::pair<int, int>, int> mid;
  auto midpoint = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    const auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    out.V.push_back(0.5 * (m.V[a] + m.V[b]));
    return mid[key] = out.numVertices() - 1;
  };
  for (const Face& f : m.F) {
    const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
    out.F.push_back({f[0], a, c});
    out.F.push_back({a, f[1], b});
    out.F.push_back({c, b, f[2]});
    out.F.push_back({a, b, c});
  }
  return out;
}

// Farthest-point seeds grown by BFS; direction = mean normal of the patch.
std::vector<int> patches(const TriMesh& m, const MeshTopology& topo, int count, std::vector<Vec3>* dirs) {
  const int nf = m.numFaces();
  std::vector<Vec3> c(nf);
  for (int f = 0; f < nf; ++f) c[f] = (m.V[m.F[f][0]] + m.V[m.F[f][1]] + m.V[m.F[f][2]]) / 3.0;
  std::vector<int> seeds{0};
  std::vector<double> dist(nf, 1e300);
  while (static_cast<int>(seeds.size()) < count) {
    int best = 0;
    for (int f = 0; f < nf; ++f) {
      dist[f] = std::min(dist[f], (c[f] - c[seeds.back()]).squaredNorm());
      if (dist[f] > dist[best]) best = f;
    }
    seeds.push_back(best);
  }
  std::vector<int> part(nf, -1), queue;
  for (int k = 0; k < count; ++k) part[seeds[k]] = k, queue.push_back(seeds[k]);
  for (size_t i = 0; i < queue.size(); ++i)
    for (const int g : topo.faceNeighbors[queue[i]])
      if (g >= 0 && part[g] < 0) part[g] = part[queue[i]], queue.push_back(g);
  for (int& p : part) p = std::max(p, 0);  // other components (none for the skull)
  dirs->assign(count, Vec3::Zero());
  for (int f = 0; f < nf; ++f) (*dirs)[part[f]] += faceAreaVector(m, f);
  for (Vec3& d : *dirs) d.normalize();
  return part;
}

}  // namespace

TEST(ArapDeformSlow, FourHundredThousandFacesInFiveParts) {
  const auto path = test::sharedMesh("skull.ply");
  if (!path) GTEST_SKIP() << "skull.ply not found";
  const LoadedMesh loaded = loadMesh(*path);
  const TriMesh m = subdivide(transformed(loaded.mesh, unitCubeTransform(loaded.mesh)));
  const MeshTopology topo = buildTopology(m);
  std::vector<Vec3> dirs;
  const std::vector<int> facePart = patches(m, topo, 5, &dirs);
  ASSERT_GE(m.numFaces(), 400000);

  double c0 = cpuSeconds();
  const ArapResult fast = deformParts(m, topo, facePart, dirs, {});
  const double fastCpu = cpuSeconds() - c0;
  c0 = cpuSeconds();
  const ArapResult ref = referenceDeformParts(m, topo, facePart, dirs, {});
  const double refCpu = cpuSeconds() - c0;
  double diff = 0.0;
  for (int v = 0; v < m.numVertices(); ++v) diff = std::max(diff, (fast.V[v] - ref.V[v]).norm());
  std::printf("%d faces, %d free vertices, %d parts: deformParts %.3f s wall (setup %.3f, iterations %.3f), "
              "%.3f s cpu; reference %.3f s wall, %.3f s cpu; ratio %.2f wall, %.2f cpu; max |dV| %.2g; "
              "violating %d -> %d, residual %.6g\n",
              m.numFaces(), fast.freeVertices, int(dirs.size()), fast.seconds, fast.secondsSetup,
              fast.secondsIterations, fastCpu, ref.seconds, refCpu, ref.seconds / fast.seconds, refCpu / fastCpu,
              diff, fast.violatingBefore, fast.violatingAfter, fast.residual);
  EXPECT_LT(diff, 1e-6);
  EXPECT_NEAR(fast.residual, ref.residual, 1e-6 * ref.residual);
  EXPECT_EQ(fast.violatingAfter, ref.violatingAfter);
  EXPECT_LT(fast.violatingAfter, fast.violatingBefore);
  // The speed ratio is printed above; `parting bench` is where speed is judged.

  TriMesh deformed = m;
  deformed.V = fast.V;
  const auto t0 = std::chrono::steady_clock::now();
  const RemeshResult r = remeshHeightField(deformed, topo, facePart, dirs);
  std::printf("remesh: %d regions, -%d +%d faces, %zu failures, %d violating left, %.3f s\n", r.remeshedRegions,
              r.removedFaces, r.addedFaces, r.failures.size(), r.violatingFaces,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  EXPECT_NO_THROW(buildTopology(r.mesh));
}
