#include "core/mesh_boolean.h"

#include "core/cgal_mesh.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Midpoint_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <cmath>
#include <map>

namespace parting {
namespace {

using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

template <class Operation>
std::optional<TriMesh> corefine(const TriMesh& a, const TriMesh& b, const Operation& operation, const char* what,
                                std::string* problem) {
  SurfaceMesh sa = toSurfaceMesh<SurfaceMesh>(a), sb = toSurfaceMesh<SurfaceMesh>(b), out;
  try {
    if (!operation(sa, sb, out)) {
      *problem = std::string("CGAL corefinement found no valid ") + what;
      return std::nullopt;
    }
  } catch (const std::exception& e) {
    *problem = std::string("CGAL corefinement failed: ") + e.what();
    return std::nullopt;
  }
  // CGAL creates the cut's vertices in an order that follows the heap
  // addresses of its boxes: two runs could write the same solid with its
  // vertices swapped.
  return canonicalOrder(fromSurfaceMesh(out));
}

}  // namespace

int firstDegenerateFace(const TriMesh& m) {
  using Simple = CGAL::Exact_predicates_inexact_constructions_kernel;
  const auto p = [&](int v) { return Simple::Point_3(m.V[v].x(), m.V[v].y(), m.V[v].z()); };
  for (int f = 0; f < m.numFaces(); ++f)
    if (CGAL::collinear(p(m.F[f][0]), p(m.F[f][1]), p(m.F[f][2]))) return f;
  return -1;
}

std::optional<TriMesh> meshDifference(const TriMesh& a, const TriMesh& b, std::string* problem) {
  return corefine(a, b, [](SurfaceMesh& x, SurfaceMesh& y, SurfaceMesh& out) {
    return PMP::corefine_and_compute_difference(x, y, out);
  }, "difference", problem);
}

std::optional<TriMesh> meshUnion(const TriMesh& a, const TriMesh& b, std::string* problem) {
  return corefine(a, b, [](SurfaceMesh& x, SurfaceMesh& y, SurfaceMesh& out) {
    return PMP::corefine_and_compute_union(x, y, out);
  }, "union", problem);
}

TriMesh collapseShortEdges(const TriMesh& m, double tolerance) {
  using Mesh = CGAL::Surface_mesh<CGAL::Exact_predicates_inexact_constructions_kernel::Point_3>;
  namespace SMS = CGAL::Surface_mesh_simplification;
  Mesh mesh = toSurfaceMesh<Mesh>(m);
  SMS::Edge_length_stop_predicate<double> stop(tolerance);
  SMS::edge_collapse(mesh, stop,
                     CGAL::parameters::get_cost(SMS::Edge_length_cost<Mesh>())
                         .get_placement(SMS::Bounded_normal_change_placement<SMS::Midpoint_placement<Mesh>>()));
  return fromSurfaceMesh(mesh);
}

TriMesh cylinder(double x, double y, double radius, double z0, double z1, int segments) {
  TriMesh c;
  for (int k = 0; k < segments; ++k) {
    const double a = 6.283185307179586 * k / segments;
    c.V.emplace_back(x + radius * std::cos(a), y + radius * std::sin(a), z0);
    c.V.emplace_back(x + radius * std::cos(a), y + radius * std::sin(a), z1);
  }
  const int bottom = c.numVertices(), top = bottom + 1;
  c.V.emplace_back(x, y, z0);
  c.V.emplace_back(x, y, z1);
  for (int k = 0; k < segments; ++k) {
    const int b0 = 2 * k, t0 = 2 * k + 1, b1 = 2 * ((k + 1) % segments), t1 = b1 + 1;
    c.F.push_back({b0, b1, t1});
    c.F.push_back({b0, t1, t0});
    c.F.push_back({bottom, b1, b0});
    c.F.push_back({top, t0, t1});
  }
  return c;
}

TriMesh icosphere(const Vec3& center, double radius, int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriMesh s;
  s.V = {Vec3(-1, t, 0), Vec3(1, t, 0), Vec3(-1, -t, 0), Vec3(1, -t, 0), Vec3(0, -1, t), Vec3(0, 1, t),
         Vec3(0, -1, -t), Vec3(0, 1, -t), Vec3(t, 0, -1), Vec3(t, 0, 1), Vec3(-t, 0, -1), Vec3(-t, 0, 1)};
  s.F = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
         {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
         {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<int, int>, int> middle;
    const auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto [it, added] = middle.emplace(key, s.numVertices());
      if (added) s.V.push_back(0.5 * (s.V[a] + s.V[b]));
      return it->second;
    };
    std::vector<Face> faces;
    faces.reserve(4 * s.F.size());
    for (const Face& f : s.F) {
      const int a = mid(f[0], f[1]), b = mid(f[1], f[2]), c = mid(f[2], f[0]);
      faces.push_back({f[0], a, c});
      faces.push_back({f[1], b, a});
      faces.push_back({f[2], c, b});
      faces.push_back({a, b, c});
    }
    s.F = std::move(faces);
  }
  for (Vec3& v : s.V) v = center + radius * v.normalized();
  return s;
}

}  // namespace parting
