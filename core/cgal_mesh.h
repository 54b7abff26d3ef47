// TriMesh <-> CGAL Surface_mesh, for any CGAL kernel: the exact one for
// corefinement and clipping (core/mold, core/print), the inexact one for
// edge collapse. Header-only because the mesh type is a template parameter;
// include it only from .cpp files that use CGAL.
#pragma once

#include "core/mesh.h"

#include <CGAL/Surface_mesh.h>

#include <vector>

namespace parting {

template <typename Mesh>
Mesh toSurfaceMesh(const TriMesh& m) {
  using Point = typename Mesh::Point;
  Mesh out;
  std::vector<typename Mesh::Vertex_index> v;
  v.reserve(m.V.size());
  for (const Vec3& p : m.V) v.push_back(out.add_vertex(Point(p.x(), p.y(), p.z())));
  for (const Face& t : m.F) out.add_face(v[t[0]], v[t[1]], v[t[2]]);
  return out;
}

/// Coordinates rounded to double; removed elements skipped; faces keep their first three vertices.
template <typename Mesh>
TriMesh fromSurfaceMesh(const Mesh& m) {
  TriMesh out;
  std::vector<int> index(m.number_of_vertices() + m.number_of_removed_vertices(), -1);
  for (const auto v : m.vertices()) {
    index[v.idx()] = out.numVertices();
    const auto& p = m.point(v);
    out.V.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
  }
  for (const auto f : m.faces()) {
    Face t{};
    int k = 0;
    for (const auto v : m.vertices_around_face(m.halfedge(f))) {
      if (k == 3) break;
      t[k++] = index[v.idx()];
    }
    out.F.push_back(t);
  }
  return out;
}

}  // namespace parting
