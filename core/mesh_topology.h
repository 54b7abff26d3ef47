// Edge-based adjacency of a TriMesh: the face graph G_F of Sec 5.1 (faces are
// nodes, shared edges are graph edges), plus boundary information.
#pragma once

#include "core/mesh.h"

#include <array>
#include <vector>

namespace parting {

/// Undirected edges and face adjacency of an edge-manifold triangle mesh.
/// Edge k of face f runs from F[f][k] to F[f][(k+1)%3].
struct MeshTopology {
  std::vector<std::array<int, 2>> edgeVertices;  ///< #E: the two vertices, smaller index first
  std::vector<std::array<int, 2>> edgeFaces;     ///< #E: the (up to) two faces; [1] == -1 on the boundary
  std::vector<std::array<int, 3>> faceEdges;     ///< #F: edge index of each face edge k
  std::vector<std::array<int, 3>> faceNeighbors; ///< #F: face across edge k, or -1 on the boundary

  int numEdges() const { return static_cast<int>(edgeVertices.size()); }
  bool isBoundaryEdge(int e) const { return edgeFaces[e][1] < 0; }
  /// The face on the other side of edge e from f (-1 on the boundary).
  int otherFace(int e, int f) const { return edgeFaces[e][0] == f ? edgeFaces[e][1] : edgeFaces[e][0]; }
};

/// Builds the topology in O(#F log #F). Throws InputError if an edge is shared
/// by more than two faces (the loader reports that earlier, with positions).
MeshTopology buildTopology(const TriMesh& mesh);

/// Edge-connected components of the faces for which `inSet[f]` is true.
/// Returns per face its component id (or -1 outside the set) and sets `count`.
std::vector<int> faceComponents(const MeshTopology& topo, const std::vector<char>& inSet, int* count);

}  // namespace parting
