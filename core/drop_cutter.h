// Drop-cutter for a ball-end tool against a triangulated height field (the
// part in its fabrication frame, Z = direction). The paper leaves the tool
// out (Sec 3.4); milling a part (Sec 8.2) needs, for every tool position
// (x, y), the lowest height at which the ball touches but does not enter the
// surface. It is exact against the triangles: the ball's centre is lifted by
// the largest of three contact kinds per triangle -- the face plane (contact
// inside the face), each edge (the ball against a line segment), each vertex
// (the ball against a point) -- so a tool path through these heights never
// gouges the part. Vertical walls below the part's boundary (the stock solid,
// core/height_field_solid.h) are touched at their top edge first, so dropping onto the
// part's triangles also clears them.
#pragma once

#include "core/mesh.h"

#include <limits>
#include <vector>

namespace parting {

/// The point of triangle abc closest to p.
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

class DropCutter {
 public:
  /// `surface` in its frame (z up), `radius` > 0 the ball's radius. The
  /// triangles are binned on a 2D grid once; queries are thread-safe.
  DropCutter(const TriMesh& surface, double radius);

  /// Height of the tool tip (the ball's lowest point, centre - radius) at
  /// (x, y) when it rests on the surface; -infinity when no triangle is within
  /// the radius horizontally.
  double tipHeight(double x, double y) const;

  /// How deep the ball with its tip at `tip` is in the surface, as `parting
  /// check` measures it (core/mill_check.h maxBallPenetration): the radius
  /// minus the distance from the ball's centre to the nearest triangle, or the
  /// radius when the centre is under a triangle (the vertical ray up from it
  /// meets one). Exact where > 0; <= 0 (not the distance) where the ball is
  /// clear. Thread-safe.
  double intrusion(const Vec3& tip) const;

  double radius() const { return radius_; }

 private:
  double centreHeightOnTriangle(int f, double x, double y) const;
  int cell(int i, int j) const { return j * nx_ + i; }
  int cellAt(double x, double y) const;  ///< -1 outside the grid

  const TriMesh& mesh_;
  double radius_;
  Vec2 lo_ = Vec2::Zero();
  double cellSize_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<int> cellStart_;   ///< #cells+1 offsets into cellFaces_
  std::vector<int> cellFaces_;   ///< faces whose xy box grown by the radius meets the cell
  std::vector<Vec3> normals_;    ///< unit face normals
};

}  // namespace parting
