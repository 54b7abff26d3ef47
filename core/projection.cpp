#include "core/projection.h"

#include <Eigen/Geometry>

#include <cmath>

namespace parting {

ProjectionFrame makeFrame(const Vec3& dir) {
  ProjectionFrame frame;
  frame.d = dir.normalized();
  // Cross with the coordinate axis least aligned with d: well conditioned.
  Eigen::Index axis = 0;
  frame.d.cwiseAbs().minCoeff(&axis);
  const Vec3 helper = Vec3::Unit(axis);
  frame.u = helper.cross(frame.d).normalized();
  frame.v = frame.d.cross(frame.u);
  return frame;
}

}  // namespace parting
