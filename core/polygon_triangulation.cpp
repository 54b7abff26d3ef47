#include "core/polygon_triangulation.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

namespace parting {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;  // info: mesh vertex id
using FaceInfoBase = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;   // info: nesting level
using FaceBase = CGAL::Constrained_triangulation_face_base_2<Kernel, FaceInfoBase>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
// No_constraint_intersection_tag: the polygon is checked to be simple first, so
// the triangulation never has to construct (Steiner) points.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::No_constraint_intersection_tag>;

}  // namespace

// Faces at odd nesting depth, counted in constraint crossings from the
// infinite face, are inside: an outer cycle with the holes it contains.
std::vector<Face> triangulateCycles(const std::vector<std::vector<int>>& cycles, const std::vector<Vec2>& points,
                                    size_t distinctVertices, const std::vector<int>& interior) {
  Cdt cdt;
  for (const int v : interior) cdt.insert(Kernel::Point_2(points[v].x(), points[v].y()))->info() = v;
  for (const auto& c : cycles) {
    std::vector<Cdt::Vertex_handle> handles;
    for (const int v : c) {
      handles.push_back(cdt.insert(Kernel::Point_2(points[v].x(), points[v].y())));
      handles.back()->info() = v;
    }
    for (size_t i = 0; i < c.size(); ++i) cdt.insert_constraint(handles[i], handles[(i + 1) % c.size()]);
  }
  if (cdt.number_of_vertices() != distinctVertices + interior.size()) return {};
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
  std::vector<Cdt::Face_handle> next{cdt.infinite_face()}, stack;
  for (int level = 0; !next.empty(); ++level) {
    std::vector<Cdt::Face_handle> seeds;
    seeds.swap(next);
    for (const auto& seed : seeds) {
      if (seed->info() != -1) continue;
      seed->info() = level;
      stack.assign(1, seed);
      while (!stack.empty()) {
        const Cdt::Face_handle f = stack.back();
        stack.pop_back();
        for (int i = 0; i < 3; ++i) {
          const Cdt::Face_handle g = f->neighbor(i);
          if (g->info() != -1) continue;
          if (cdt.is_constrained(Cdt::Edge(f, i))) {
            next.push_back(g);
          } else {
            g->info() = level;
            stack.push_back(g);
          }
        }
      }
    }
  }
  std::vector<Face> tris;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->info() % 2 == 1) tris.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  return tris;
}

namespace {

double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

// Andrew's monotone chain.
std::vector<Vec2> convexHull(std::vector<Vec2> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) { return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y(); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Vec2> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

}  // namespace parting
