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

// Sec 6.4 interpolates heights inside the hole: the region grows by rings of
// faces that are fine (d.n > 0, not covered), and their inner vertices must
// stay where they are rather than vanish under a flat lid. One pushed vertex
// folds its star over its neighbours; only that vertex may go.
TEST(HeightFieldRemesh, GrownRingsKeepTheirInteriorVertices) {
  const int n = 16;
  TriMesh m = makeWavyGrid(n);
  fold(m, n, 8, 8, {1.6, 0.3});
  const MeshTopology topo = buildTopology(m);
  const std::vector<int> facePart(m.numFaces(), 0);
  const std::vector<Vec3> dirs = {Vec3::UnitZ()};
  const RemeshResult r = remeshHeightField(m, topo, facePart, dirs);
  ASSERT_TRUE(r.failures.empty()) << r.failures.front();
  EXPECT_EQ(r.remeshedRegions, 1);
  EXPECT_GT(r.removedFaces, 6);  // more than the star of the folded vertex: the region grew
  EXPECT_EQ(m.numVertices() - r.mesh.numVertices(), 1);  // only the folded vertex is gone
  EXPECT_EQ(violating(r.mesh, r.facePart, dirs), 0);
  EXPECT_EQ(overlappingPairs(r.mesh, r.facePart, dirs, 0), 0u);
  for (int v = 0; v < r.mesh.numVertices(); ++v) EXPECT_TRUE(r.mesh.V[v] == m.V[r.sourceVertex[v]]);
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

namespace {

// The crude split: +z where n.z >= 0, else -z, smoothed by three majority
// rounds (which leaves violating faces along the seams), one part per
// connected component.
std::vector<int> signSplitLabeling(const TriMesh& m, const MeshTopology& topo, std::vector<Vec3>* dirs) {
  const int nf = m.numFaces();
  std::vector<int> label(nf);
  for (int f = 0; f < nf; ++f) label[f] = faceAreaVector(m, f).z() >= 0 ? 0 : 1;
  for (int round = 0; round < 3; ++round) {
    std::vector<int> next = label;
    for (int f = 0; f < nf; ++f) {
      int other = 0;
      for (const int g : topo.faceNeighbors[f]) other += g >= 0 && label[g] != label[f];
      if (other >= 2) next[f] = 1 - label[f];
    }
    label = next;
  }
  std::vector<int> part(nf, -1);
  dirs->clear();
  for (int l = 0; l < 2; ++l) {
    std::vector<char> in(nf);
    for (int f = 0; f < nf; ++f) in[f] = label[f] == l;
    int count = 0;
    const std::vector<int> comp = faceComponents(topo, in, &count);
    const int base = static_cast<int>(dirs->size());
    dirs->resize(base + count, Vec3(0, 0, l == 0 ? 1.0 : -1.0));
    for (int f = 0; f < nf; ++f)
      if (comp[f] >= 0) part[f] = base + comp[f];
  }
  return part;
}

bool boundaryProjectsSimply(const TriMesh& m, const MeshTopology& topo, const std::vector<int>& facePart,
                            const Vec3& d, int part) {
  const ProjectionFrame frame = makeFrame(d);
  std::vector<Vec2> pts(m.V.size());
  for (size_t v = 0; v < m.V.size(); ++v) pts[v] = frame.project(m.V[v]);
  std::vector<std::array<int, 2>> segments;
  for (int e = 0; e < topo.numEdges(); ++e) {
    const auto [f0, f1] = topo.edgeFaces[e];
    if ((facePart[f0] == part) != (f1 >= 0 && facePart[f1] == part)) segments.push_back(topo.edgeVertices[e]);
  }
  return findIntersectingSegments(pts, segments).empty();
}

struct RealCase {
  std::string mesh;
  int patches;  // 0 = the crude sign split
};

}  // namespace

// Deformation then remeshing on real scans. Every part the remesher reports no
// failure for is a height field: all faces pass (C1) as the checker tests it,
// and, if its boundary projects simply, no two of its faces overlap (C2) —
// Lipman's condition (Sec 3). The result stays a closed manifold with the same
// seams.
class RemeshRealMesh : public ::testing::TestWithParam<RealCase> {};

TEST_P(RemeshRealMesh, PartsWithoutFailuresAreHeightFields) {
  const auto path = test::sharedMesh(GetParam().mesh);
  if (!path) GTEST_SKIP() << GetParam().mesh << " not found";
  const LoadedMesh loaded = loadMesh(*path);
  const TriMesh m = transformed(loaded.mesh, unitCubeTransform(loaded.mesh));
  const MeshTopology topo = buildTopology(m);
  std::vector<Vec3> dirs;
  const std::vector<int> facePart =
      GetParam().patches > 0 ? test::patchLabeling(m, topo, GetParam().patches, &dirs) : signSplitLabeling(m, topo, &dirs);
  const int parts = static_cast<int>(dirs.size());

  const ArapResult arap = deformParts(m, topo, facePart, dirs, {});
  TriMesh deformed = m;
  deformed.V = arap.V;
  const auto t0 = std::chrono::steady_clock::now();
  const RemeshResult r = remeshHeightField(deformed, topo, facePart, dirs);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<char> failed(parts, 0), simple(parts, 0);
  for (const std::string& line : r.failures) {
    ASSERT_EQ(line.rfind("part ", 0), 0u) << line;
    EXPECT_NE(line.find(" could not be remeshed: "), std::string::npos) << line;
    failed[std::stoi(line.substr(5))] = 1;
  }
  int simpleParts = 0;
  for (int p = 0; p < parts; ++p) {
    simple[p] = boundaryProjectsSimply(m, topo, facePart, dirs[p], p);
    simpleParts += simple[p];
    if (failed[p]) continue;
    if (simple[p]) EXPECT_EQ(overlappingPairs(r.mesh, r.facePart, dirs, p), 0u) << "part " << p;
  }
  for (int f = 0; f < r.mesh.numFaces(); ++f) {
    const Vec3 a = faceAreaVector(r.mesh, f);
    if (!failed[r.facePart[f]]) EXPECT_GE(dirs[r.facePart[f]].dot(a), -1e-9 * a.norm()) << "face " << f;
  }
  const MeshTopology after = buildTopology(r.mesh);
  for (int e = 0; e < after.numEdges(); ++e) ASSERT_FALSE(after.isBoundaryEdge(e));
  EXPECT_EQ(seamEdges(r.mesh, r.facePart, r.sourceVertex), seamEdges(m, facePart, identity(m.numVertices())));
  EXPECT_GT(arap.violatingBefore, 0);
  EXPECT_LT(arap.violatingAfter, arap.violatingBefore);
  EXPECT_GT(r.remeshedRegions, 0);
  if (GetParam().patches > 0) {
    // Patches with a simple boundary are always fixed on these meshes.
    for (int p = 0; p < parts; ++p) EXPECT_FALSE(simple[p] && failed[p]) << "part " << p << " failed";
  }
  std::printf("%s, %d parts (%d with simple boundary): ARAP %d -> %d violating (%.3f s); remesh %d regions, "
              "-%d +%d faces, %d violating left in %zu failed regions (%.3f s)\n",
              GetParam().mesh.c_str(), parts, simpleParts, arap.violatingBefore, arap.violatingAfter, arap.seconds,
              r.remeshedRegions, r.removedFaces, r.addedFaces, r.violatingFaces, r.failures.size(), seconds);
}

INSTANTIATE_TEST_SUITE_P(Scans, RemeshRealMesh,
                         ::testing::Values(RealCase{"bimba.ply", 10}, RealCase{"bimba.ply", 30},
                                           RealCase{"spot.ply", 10}, RealCase{"bimba.ply", 0},
                                           RealCase{"spot.ply", 0}),
                         [](const auto& info) {
                           std::string name = info.param.mesh.substr(0, info.param.mesh.find('.'));
                           return name + (info.param.patches > 0 ? "_patches" + std::to_string(info.param.patches)
                                                                 : "_signSplit");
                         });
