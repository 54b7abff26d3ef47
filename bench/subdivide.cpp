#include "bench/subdivide.h"

#include "core/mesh_topology.h"

namespace parting::bench {

TriMesh subdivideMidpoint(const TriMesh& mesh) {
  const MeshTopology topo = buildTopology(mesh);
  TriMesh out;
  out.V = mesh.V;
  out.V.reserve(mesh.V.size() + topo.numEdges());
  const int base = mesh.numVertices();
  for (int e = 0; e < topo.numEdges(); ++e)
    out.V.push_back(0.5 * (mesh.V[topo.edgeVertices[e][0]] + mesh.V[topo.edgeVertices[e][1]]));
  out.F.reserve(mesh.F.size() * 4);
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Face& t = mesh.F[f];
    const int m0 = base + topo.faceEdges[f][0], m1 = base + topo.faceEdges[f][1], m2 = base + topo.faceEdges[f][2];
    out.F.push_back({t[0], m0, m2});
    out.F.push_back({m0, t[1], m1});
    out.F.push_back({m2, m1, t[2]});
    out.F.push_back({m0, m1, m2});
  }
  return out;
}

TriMesh subdivideToAtLeast(TriMesh mesh, int faces) {
  while (mesh.numFaces() > 0 && mesh.numFaces() < faces) mesh = subdivideMidpoint(mesh);
  return mesh;
}

}  // namespace parting::bench
