// Timing of the constrained ARAP on a 400k-face mesh (Sec 7: "10 iterations of
// ARAP deformation amounts to 5 seconds" for the 200k-vertex lion vase; our
// target is <= 1.5 s on 2 cores) and agreement with the serial SVD reference.
#include "core/arap_deform.h"
#include "core/height_field_remesh.h"
#include "core/mesh_io.h"
#include "core/mesh_topology.h"
#include "tests/support.h"

// The benchmark's reference has no library target of its own.
#include "bench/reference_arap.h"
#include "bench/subdivide.h"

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

}  // namespace

TEST(ArapDeformSlow, FourHundredThousandFacesInFiveParts) {
  const auto path = test::sharedMesh("skull.ply");
  if (!path) GTEST_SKIP() << "skull.ply not found";
  const LoadedMesh loaded = loadMesh(*path);
  const TriMesh m = bench::subdivideMidpoint(transformed(loaded.mesh, unitCubeTransform(loaded.mesh)));
  const MeshTopology topo = buildTopology(m);
  std::vector<Vec3> dirs;
  const std::vector<int> facePart = test::patchLabeling(m, topo, 5, &dirs);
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
