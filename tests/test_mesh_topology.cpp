#include "core/errors.h"
#include "core/mesh_topology.h"
#include "tests/support.h"

#include <gtest/gtest.h>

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
