// The projection P = I - d d^T of Sec 3 (C2), expressed in an orthonormal
// frame (u, v, d) so that projected points are 2D. Every stage that projects
// along a direction (occlusion, remeshing, the checker) uses this one frame so
// that their exact 2D predicates see the same coordinates.
#pragma once

#include "core/mesh.h"

namespace parting {

struct ProjectionFrame {
  Vec3 d = Vec3::UnitZ();  ///< fabrication direction (unit)
  Vec3 u = Vec3::UnitX();  ///< first in-plane axis
  Vec3 v = Vec3::UnitY();  ///< second in-plane axis; (u, v, d) is right-handed

  /// 2D coordinates of p in the plane orthogonal to d. A face with d.n > 0 maps
  /// to a counter-clockwise triangle.
  Vec2 project(const Vec3& p) const { return {u.dot(p), v.dot(p)}; }
  /// Height of p along d.
  double height(const Vec3& p) const { return d.dot(p); }
};

/// A deterministic right-handed frame with d as its third axis (d need not be unit).
ProjectionFrame makeFrame(const Vec3& d);

}  // namespace parting
