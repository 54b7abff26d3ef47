#include "core/solid_query.h"

#include "core/cgal_mesh.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace parting {
namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, CGAL::AABB_face_graph_triangle_primitive<Mesh>>>;
Kernel::Point_3 point(const Vec3& p) { return {p.x(), p.y(), p.z()}; }
}  // namespace

// The tree refers to the mesh and the side test to the tree: all three live
// in one heap object so that they never move apart.
struct SolidQuery::Impl {
  Mesh mesh;
  Tree tree;
  CGAL::Side_of_triangle_mesh<Mesh, Kernel> inside;
  explicit Impl(const TriMesh& m)
      : mesh(toSurfaceMesh<Mesh>(m)), tree(faces(mesh).first, faces(mesh).second, mesh), inside(tree) {
    tree.accelerate_distance_queries();
  }
};

SolidQuery::SolidQuery(const TriMesh& mesh) : impl_(std::make_unique<Impl>(mesh)), box_(boundingBox(mesh)) {}
SolidQuery::~SolidQuery() = default;

bool SolidQuery::contains(const Vec3& p) const { return impl_->inside(point(p)) == CGAL::ON_BOUNDED_SIDE; }

double SolidQuery::distance(const Vec3& p) const { return std::sqrt(impl_->tree.squared_distance(point(p))); }

Vec3 SolidQuery::closestPoint(const Vec3& p) const {
  const Kernel::Point_3 q = impl_->tree.closest_point(point(p));
  return {q.x(), q.y(), q.z()};
}

double SolidQuery::rayDistance(const Vec3& origin, const Vec3& direction) const {
  const Kernel::Ray_3 ray(point(origin), Kernel::Vector_3(direction.x(), direction.y(), direction.z()));
  const auto hit = impl_->tree.first_intersection(ray);
  if (!hit) return std::numeric_limits<double>::infinity();
  // A ray meets a triangle in a point, or in a segment when it runs in its plane: the segment's nearer end.
  double best = std::numeric_limits<double>::infinity();
  const auto distanceTo = [&](const Kernel::Point_3& q) {
    best = std::min(best, std::sqrt(CGAL::squared_distance(point(origin), q)));
  };
  if (const auto* p = boost::get<Kernel::Point_3>(&hit->first)) distanceTo(*p);
  if (const auto* s = boost::get<Kernel::Segment_3>(&hit->first)) distanceTo(s->source()), distanceTo(s->target());
  return best;
}

}  // namespace parting
