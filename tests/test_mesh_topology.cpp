#include "core/errors.h"
#include "core/mesh_topology.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <tuple>

using namespace parting;

TEST(MeshTopology, ClosedSphereHasNoBoundaryAndEulerCharacteristicTwo) {
  const TriMesh sphere = test::makeSphere(12, 24);
  const MeshTopology topo = buildTopology(sphere);
  for (int e = 0; e < topo.numEdges(); ++e) EXPECT_FALSE(topo.isBoundaryEdge(e));
  EXPECT_EQ(sphere.numVertices() - topo.numEdges() + sphere.numFaces(), 2);
  EXPECT_GT(signedVolume(sphere), 0.0);
}

TEST(MeshTopology, HemisphereBoundaryIsTheEquator) {
  const int segments = 20;
  const TriMesh h = test::makeHemisphere(6, segments);
  const MeshTopology topo = buildTopology(h);
  int boundary = 0;
  for (int e = 0; e < topo.numEdges(); ++e) boundary += topo.isBoundaryEdge(e);
  EXPECT_EQ(boundary, segments);
}

TEST(MeshTopology, BoxIsClosedAndOutward) {
  const TriMesh box = test::makeBox(1, 2, 3, 3);
  const MeshTopology topo = buildTopology(box);
  for (int e = 0; e < topo.numEdges(); ++e) EXPECT_FALSE(topo.isBoundaryEdge(e));
  EXPECT_NEAR(signedVolume(box), 6.0, 1e-12);
}

TEST(MeshTopology, ThreeFacesOnOneEdgeIsRejected) {
  TriMesh m;
  m.V = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  m.F = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  EXPECT_THROW(buildTopology(m), InputError);
}

TEST(MeshTopology, ComponentsOfASubset) {
  const TriMesh sphere = test::makeSphere(8, 16);
  const MeshTopology topo = buildTopology(sphere);
  std::vector<char> upper(sphere.numFaces());
  for (int f = 0; f < sphere.numFaces(); ++f) upper[f] = faceNormal(sphere, f).z() > 0.3;
  int count = 0;
  faceComponents(topo, upper, &count);
  EXPECT_EQ(count, 1);
}

TEST(CanonicalOrder, DependsOnTheGeometryAloneAndKeepsTheOrientation) {
  const TriMesh sphere = test::makeSphere(8, 12);
  // The same surface with its vertices reversed, its faces reversed and each
  // face rotated by one.
  TriMesh shuffled;
  const int n = sphere.numVertices();
  for (int v = n - 1; v >= 0; --v) shuffled.V.push_back(sphere.V[v]);
  for (int f = sphere.numFaces() - 1; f >= 0; --f) {
    const Face& t = sphere.F[f];
    shuffled.F.push_back({n - 1 - t[1], n - 1 - t[2], n - 1 - t[0]});
  }
  const TriMesh a = canonicalOrder(sphere), b = canonicalOrder(shuffled);
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.F, b.F);
  EXPECT_NEAR(signedVolume(a), signedVolume(sphere), 1e-12);
  for (size_t v = 1; v < a.V.size(); ++v)
    EXPECT_TRUE(std::tie(a.V[v - 1].x(), a.V[v - 1].y(), a.V[v - 1].z()) <= std::tie(a.V[v].x(), a.V[v].y(), a.V[v].z()));
}
