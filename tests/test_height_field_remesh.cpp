#include "core/arap_deform.h"
#include "core/errors.h"
#include "core/height_field_remesh.h"
#include "core/mesh_io.h"
#include "core/mesh_topology.h"
#include "core/overlap.h"
#include "core/projection.h"
#include "tests/support.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <map>
#include <set>

using namespace parting;

namespace {

// Grid on [0,1]^2 with gentle heights, two triangles per cell, CCW seen from +z.
TriMesh makeWavyGrid(int n) {
  TriMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = double(i) / n, y = double(j) / n;
      m.V.push_back({x, y, 0.05 * std::sin(3 * x) * std::cos(2 * y)});
    }
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.F.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.F.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

// Pushes grid vertex (i, j) sideways past its neighbour: some of its faces
// flip in projection (they face -z).
void fold(TriMesh& m, int n, int i, int j, const Vec2& push) {
  Vec3& p = m.V[j * (n + 1) + i];
  p.x() += push.x() / n;
  p.y() += push.y() / n;
}

int violating(const TriMesh& m, const std::vector<int>& facePart, const std::vector<Vec3>& dirs) {
  int count = 0;
  for (int f = 0; f < m.numFaces(); ++f) count += violatesC1(dirs[facePart[f]].normalized(), faceAreaVector(m, f));
  return count;
}

// Pairs of faces of one part that overlap in the projection along its direction.
size_t overlappingPairs(const TriMesh& m, const std::vector<int>& facePart, const std::vector<Vec3>& dirs, int part) {
  const ProjectionFrame frame = makeFrame(dirs[part]);
  std::vector<Vec2> pts(m.V.size());
  for (size_t v = 0; v < m.V.size(); ++v) pts[v] = frame.project(m.V[v]);
  std::vector<Face> tris;
  for (int f = 0; f < m.numFaces(); ++f)
    if (facePart[f] == part) tris.push_back(m.F[f]);
  return findOverlappingTriangles(pts, tris).size();
}

// Undirected edges between faces of different parts (or on the mesh
// boundary), as pairs of input vertex ids with the parts on both sides.
std::set<std::tuple<int, int, int, int>> seamEdges(const TriMesh& m, const std::vector<int>& facePart,
                                                   const std::vector<int>& toInputVertex) {
  const MeshTopology topo = buildTopology(m);
  std::set<std::tuple<int, int, int, int>> seams;
  for (int e = 0; e < topo.numEdges(); ++e) {
    const auto [f0, f1] = topo.edgeFaces[e];
    const int p0 = facePart[f0], p1 = f1 >= 0 ? facePart[f1] : -1;
    if (p0 == p1) continue;
    const int a = toInputVertex[topo.edgeVertices[e][0]], b = toInputVertex[topo.edgeVertices[e][1]];
    seams.emplace(std::min(a, b), std::max(a, b), std::min(p0, p1), std::max(p0, p1));
  }
  return seams;
}

std::vector<int> identity(int n) {
  std::vector<int> ids(n);
  for (int i = 0; i < n; ++i) ids[i] = i;
  return ids;
}

}  // namespace

TEST(HeightFieldRemesh, NothingChangesWithoutViolations) {
  const TriMesh m = makeWavyGrid(12);
  const MeshTopology topo = buildTopology(m);
  const std::vector<int> facePart(m.numFaces(), 0);
  const RemeshResult r = remeshHeightField(m, topo, facePart, {Vec3::UnitZ()});
  EXPECT_EQ(r.removedFaces, 0);
  EXPECT_EQ(r.addedFaces, 0);
  EXPECT_TRUE(r.failures.empty());
  ASSERT_EQ(r.mesh.numVertices(), m.numVertices());
  ASSERT_EQ(r.mesh.numFaces(), m.numFaces());
  for (int f = 0; f < m.numFaces(); ++f) EXPECT_EQ(r.mesh.F[f], m.F[f]);
  for (int v = 0; v < m.numVertices(); ++v) EXPECT_TRUE(r.mesh.V[v] == m.V[v]);
  EXPECT_EQ(r.sourceFace, identity(m.numFaces()));
  EXPECT_EQ(r.sourceVertex, identity(m.numVertices()));
}

TEST(HeightFieldRemesh, FoldedFacesAreReplacedByAHeightField) {
  const int n = 16;
  TriMesh m = makeWavyGrid(n);
  fold(m, n, 5, 5, {1.6, 0.3});
  fold(m, n, 11, 9, {-0.4, 1.7});
  const MeshTopology topo = buildTopology(m);
  const std::vector<int> facePart(m.numFaces(), 0);
  const std::vector<Vec3> dirs = {Vec3::UnitZ()};
  ASSERT_GT(violating(m, facePart, dirs), 2);
  ASSERT_GT(overlappingPairs(m, facePart, dirs, 0), 0u);

  const RemeshResult r = remeshHeightField(m, topo, facePart, dirs);
  EXPECT_TRUE(r.failures.empty()) << r.failures.front();
  EXPECT_EQ(r.remeshedRegions, 2);
  EXPECT_GT(r.removedFaces, 0);
  EXPECT_EQ(r.addedFaces, r.removedFaces - 2 * (m.numVertices() - r.mesh.numVertices()));  // Euler: disk patches
  EXPECT_LT(r.mesh.numVertices(), m.numVertices());  // the folded vertices were interior and are gone
  EXPECT_EQ(r.violatingFaces, 0);
  EXPECT_EQ(violating(r.mesh, r.facePart, dirs), 0);
  for (int f = 0; f < r.mesh.numFaces(); ++f) EXPECT_GT(faceAreaVector(r.mesh, f).z(), 0.0);
  EXPECT_EQ(overlappingPairs(r.mesh, r.facePart, dirs, 0), 0u);  // (C2): the part is a height field
  // Still a manifold disk with the same boundary, and positions are copied exactly.
  const MeshTopology after = buildTopology(r.mesh);
  EXPECT_EQ(r.mesh.numVertices() - after.numEdges() + r.mesh.numFaces(), 1);
  EXPECT_EQ(seamEdges(r.mesh, r.facePart, r.sourceVertex), seamEdges(m, facePart, identity(m.numVertices())));
  for (int v = 0; v < r.mesh.numVertices(); ++v) EXPECT_TRUE(r.mesh.V[v] == m.V[r.sourceVertex[v]]);
  for (int f = 0; f < r.mesh.numFaces(); ++f)
    if (r.sourceFace[f] >= 0)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(r.sourceVertex[r.mesh.F[f][k]], m.F[r.sourceFace[f]][k]);
  // Surviving faces keep their relative order, new faces come last.
  for (int f = 1; f < r.mesh.numFaces(); ++f)
    if (r.sourceFace[f] >= 0) EXPECT_GT(r.sourceFace[f], r.sourceFace[f - 1]);
}

TEST(HeightFieldRemesh, PartBoundaryEdgesAreKeptExactly) {
  // Two parts meeting along x = 0.5; folds right next to the seam on both sides,
  // the right part with a tilted direction.
  const int n = 20;
  TriMesh m = makeWavyGrid(n);
  fold(m, n, 9, 10, {1.5, 0.2});   // left of the seam, leaning right
  fold(m, n, 11, 6, {-1.5, 0.3});  // right of the seam, leaning left
  const MeshTopology topo = buildTopology(m);
  std::vector<int> facePart(m.numFaces());
  for (int f = 0; f < m.numFaces(); ++f) facePart[f] = (f / 2) % n < n / 2 ? 0 : 1;
  const std::vector<Vec3> dirs = {Vec3::UnitZ(), Vec3(0.05, 0.0, 1.0)};
  ASSERT_GT(violating(m, facePart, dirs), 0);
  const RemeshResult r = remeshHeightField(m, topo, facePart, dirs);
  EXPECT_TRUE(r.failures.empty()) << r.failures.front();
  EXPECT_EQ(r.violatingFaces, 0);
  EXPECT_EQ(violating(r.mesh, r.facePart, dirs), 0);
  for (int p = 0; p < 2; ++p) EXPECT_EQ(overlappingPairs(r.mesh, r.facePart, dirs, p), 0u) << "part " << p;
  EXPECT_EQ(seamEdges(r.mesh, r.facePart, r.sourceVertex), seamEdges(m, facePart, identity(m.numVertices())));
  EXPECT_NO_THROW(buildTopology(r.mesh));
}

TEST(HeightFieldRemesh, ResultDoesNotDependOnTheThreadCount) {
  const int n = 24;
  TriMesh m = makeWavyGrid(n);
  for (const int i : {4, 12, 20})
    for (const int j : {4, 16}) fold(m, n, i, j, {1.6, 0.4});
  const MeshTopology topo = buildTopology(m);
  std::vector<int> facePart(m.numFaces());
  for (int f = 0; f < m.numFaces(); ++f) facePart[f] = (f / 2) / n < n / 2 ? 0 : 1;
  const std::vector<Vec3> dirs = {Vec3::UnitZ(), Vec3::UnitZ()};
  RemeshResult one;
  {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = remeshHeightField(m, topo, facePart, dirs);
  }
  const RemeshResult many = remeshHeightField(m, topo, facePart, dirs);
  EXPECT_EQ(one.remeshedRegions, 6);
  EXPECT_EQ(one.mesh.F, many.mesh.F);
  EXPECT_EQ(one.sourceVertex, many.sourceVertex);
  EXPECT_EQ(one.failures, many.failures);
}

TEST(HeightFieldRemesh, RegionThatWouldTakeTheWholePartIsReported) {
  // Seen from -z the hemisphere faces away everywhere: nothing can be fixed.
  const TriMesh h = test::makeHemisphere(6, 24);
  const MeshTopology topo = buildTopology(h);
  const std::vector<int> facePart(h.numFaces(), 0);
  const RemeshResult r = remeshHeightField(h, topo, facePart, {-Vec3::UnitZ()});
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_NE(r.failures[0].find("part 0: "), std::string::npos) << r.failures[0];
  EXPECT_NE(r.failures[0].find("whole part"), std::string::npos) << r.failures[0];
  EXPECT_EQ(r.removedFaces, 0);
  EXPECT_EQ(r.mesh.numFaces(), h.numFaces());
  EXPECT_EQ(r.violatingFaces, h.numFaces());
}

TEST(HeightFieldRemesh, RegionUnderAnOverhangFailsAndKeepsItsFaces) {
  // The spiral ramp overlaps itself; a fold in its lower turn lies under the
  // upper turn, which no growth within maxRings can get rid of.
  TriMesh ramp = test::makeSpiralRamp(1.5, 96, 4);
  const int across = 4;
  const int v = 10 * (across + 1) + 2;  // step 10 of the lower turn, middle of the strip
  ramp.V[v] += 2.5 * (ramp.V[v + across + 1] - ramp.V[v]);  // pushed past the next step
  const MeshTopology topo = buildTopology(ramp);
  const std::vector<int> facePart(ramp.numFaces(), 0);
  const std::vector<Vec3> dirs = {Vec3::UnitZ()};
  const int before = violating(ramp, facePart, dirs);
  ASSERT_GT(before, 0);
  RemeshOptions options;
  options.maxRings = 2;
  const RemeshResult r = remeshHeightField(ramp, topo, facePart, dirs, options);
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_NE(r.failures[0].find("overlap"), std::string::npos) << r.failures[0];
  EXPECT_EQ(r.mesh.numFaces(), ramp.numFaces());
  EXPECT_EQ(r.violatingFaces, before);
}

TEST(HeightFieldRemesh, RejectsInconsistentInput) {
  const TriMesh m = makeWavyGrid(4);
  const MeshTopology topo = buildTopology(m);
  EXPECT_THROW(remeshHeightField(m, topo, std::vector<int>(5, 0), {Vec3::UnitZ()}), InputError);
  EXPECT_THROW(remeshHeightField(m, topo, std::vector<int>(m.numFaces(), 2), {Vec3::UnitZ()}), InputError);
}
