// Point queries on a closed triangle mesh: inside or not (CGAL's
// Side_of_triangle_mesh, exact predicates), distance, closest point and the
// first hit along a ray (one AABB tree). The mold's key placement, `parting
// check`'s key item and the print pieces' offset caps ask them; the CGAL
// types stay in the .cpp.
#pragma once

#include "core/mesh.h"

#include <array>
#include <memory>

namespace parting {

class SolidQuery {
 public:
  explicit SolidQuery(const TriMesh& mesh);
  ~SolidQuery();
  SolidQuery(const SolidQuery&) = delete;
  SolidQuery& operator=(const SolidQuery&) = delete;

  /// Strictly inside the solid (a point on its surface is not).
  bool contains(const Vec3& p) const;
  double distance(const Vec3& p) const;
  Vec3 closestPoint(const Vec3& p) const;
  /// Distance from `origin` along the unit `direction` to the first surface
  /// point, infinity when the ray leaves without a hit.
  double rayDistance(const Vec3& origin, const Vec3& direction) const;
  /// The mesh's bounding box {min, max}.
  const std::array<Vec3, 2>& box() const { return box_; }
  /// `p` within `margin` of the bounding box.
  bool near(const Vec3& p, double margin) const {
    return (p.array() >= box_[0].array() - margin).all() && (p.array() <= box_[1].array() + margin).all();
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::array<Vec3, 2> box_;
};

}  // namespace parting
