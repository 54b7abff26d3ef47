// Orbit camera of the viewer: a target point, a distance and an orientation
// (quaternion, so orbiting has no gimbal lock). Pure math, no GL: the editor,
// the screenshot command and the brush's picking ray all use the same camera.
#pragma once

#include "core/mesh.h"

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>

namespace parting {

/// A ray in world coordinates (direction unit length).
struct Ray {
  Vec3 origin = Vec3::Zero();
  Vec3 direction = -Vec3::UnitZ();
};

struct Camera {
  Vec3 target = Vec3::Zero();                             ///< orbit centre, world units
  double distance = 3.0;                                  ///< eye-target distance, world units
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< camera-to-world; the eye looks along -z
  double fovYDegrees = 35.0;                              ///< vertical field of view, degrees
  double sceneRadius = 1.0;                               ///< bounding radius of the scene, sets the clip planes

  Vec3 eye() const;
  Vec3 right() const;
  Vec3 up() const;
  Vec3 forward() const;  ///< unit viewing direction
  /// World-to-camera matrix.
  Eigen::Matrix4f view() const;
  /// Perspective projection for a width/height aspect ratio.
  Eigen::Matrix4f projection(double aspect) const;

  /// Turntable-free orbit: `dx`, `dy` in pixels of a viewport `height` pixels tall.
  void orbit(double dx, double dy, int height);
  /// Turns the view about the current up axis, then the right axis (radians).
  void turn(double yawRadians, double pitchRadians);
  /// Moves the target in the view plane by a pixel offset.
  void pan(double dx, double dy, int height);
  /// Scales the distance by 0.9^steps (positive = closer).
  void zoom(double steps);
  /// Centres on the box and sets the distance so its bounding sphere fills the view.
  void fit(const Vec3& lo, const Vec3& hi);
  /// Looks along `direction` (eye on the opposite side of the target) with `up` as the screen's up.
  void lookAlong(const Vec3& direction, const Vec3& up);
  /// The ray through pixel (x, y), y measured from the top, of a width x height viewport.
  Ray pixelRay(double x, double y, int width, int height) const;
};

/// Standard views: "+x", "-x", "+y", "-y", "+z", "-z" look at the scene *from*
/// that side (Y is up except for the ±y views); "iso" is the default oblique
/// view. Returns false for an unknown name.
bool setStandardView(Camera& camera, const std::string& name);
/// Looks at the scene from the side `d` points to (a part's fabrication
/// direction: the part is then seen as the height field it is, Sec 3).
void viewFromDirection(Camera& camera, const Vec3& d);

nlohmann::json cameraToJson(const Camera& camera);
/// Reads what cameraToJson wrote; fields that are absent keep their value.
void cameraFromJson(const nlohmann::json& j, Camera& camera);

}  // namespace parting
