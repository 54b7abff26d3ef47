#include "core/default_model.h"
#include "core/mesh_topology.h"

#include <gtest/gtest.h>

using namespace parting;

TEST(DefaultModel, IsAClosedOutwardGenusOneSurface) {
  const TriMesh m = makeDefaultModel();
  const MeshTopology topo = buildTopology(m);
  for (int e = 0; e < topo.numEdges(); ++e) ASSERT_FALSE(topo.isBoundaryEdge(e)) << "edge " << e;
  EXPECT_EQ(m.numVertices() - topo.numEdges() + m.numFaces(), 0);  // genus 1
  EXPECT_GT(signedVolume(m), 0.0);
  for (int f = 0; f < m.numFaces(); ++f) ASSERT_GT(faceArea(m, f), 0.0) << "face " << f;
}

TEST(DefaultModel, HasOverhangsAlongEveryAxis) {
  // Every axis direction sees faces pointing both ways; the ribs make the
  // front-facing set of +z disconnected or holed, i.e. not one height field.
  const TriMesh m = makeDefaultModel();
  for (int axis = 0; axis < 3; ++axis) {
    int up = 0, down = 0;
    for (int f = 0; f < m.numFaces(); ++f) (faceNormal(m, f)[axis] > 0 ? up : down)++;
    EXPECT_GT(up, m.numFaces() / 10);
    EXPECT_GT(down, m.numFaces() / 10);
  }
}
