#include "render/camera.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace parting {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d anyPerpendicular(const Vec3& d) {
  const Vec3 a = std::abs(d.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return d.cross(a).normalized();
}

}  // namespace

Vec3 Camera::eye() const { return target - forward() * distance; }
Vec3 Camera::right() const { return orientation * Vec3::UnitX(); }
Vec3 Camera::up() const { return orientation * Vec3::UnitY(); }
Vec3 Camera::forward() const { return orientation * -Vec3::UnitZ(); }

Eigen::Matrix4f Camera::view() const {
  const Eigen::Matrix3d r = orientation.toRotationMatrix().transpose();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = r;
  m.topRightCorner<3, 1>() = -r * eye();
  return m.cast<float>();
}

Eigen::Matrix4f Camera::projection(double aspect) const {
  // Clip planes from the scene's bounding sphere around the target, so the
  // depth range stays tight at every zoom level.
  const double farPlane = distance + 2.0 * sceneRadius;
  const double nearPlane = std::max(farPlane * 1e-4, distance - 2.0 * sceneRadius);
  const double f = 1.0 / std::tan(fovYDegrees * kPi / 360.0);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = f;
  p(2, 2) = (farPlane + nearPlane) / (nearPlane - farPlane);
  p(2, 3) = 2.0 * farPlane * nearPlane / (nearPlane - farPlane);
  p(3, 2) = -1.0;
  return p.cast<float>();
}

void Camera::orbit(double dx, double dy, int height) {
  const double scale = 3.0 / std::max(height, 1);  // a drag over the full height turns ~170 degrees
  turn(-dx * scale, -dy * scale);
}

void Camera::turn(double yawRadians, double pitchRadians) {
  const Eigen::AngleAxisd yaw(yawRadians, up());
  const Eigen::AngleAxisd pitch(pitchRadians, right());
  orientation = (yaw * pitch * orientation).normalized();
}

void Camera::pan(double dx, double dy, int height) {
  const double worldPerPixel =
      2.0 * distance * std::tan(fovYDegrees * kPi / 360.0) / std::max(height, 1);
  target += (-dx * right() + dy * up()) * worldPerPixel;
}

void Camera::zoom(double steps) { distance = std::max(distance * std::pow(0.9, steps), sceneRadius * 1e-3); }

void Camera::fit(const Vec3& lo, const Vec3& hi) {
  target = 0.5 * (lo + hi);
  sceneRadius = std::max(0.5 * (hi - lo).norm(), 1e-9);
  distance = sceneRadius / std::sin(fovYDegrees * kPi / 360.0) * 1.05;
}

void Camera::lookAlong(const Vec3& direction, const Vec3& upHint) {
  const Vec3 back = -direction.normalized();  // camera +z
  Vec3 x = upHint.cross(back);
  if (x.norm() < 1e-9) x = anyPerpendicular(back);
  x.normalize();
  const Vec3 y = back.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = back;
  orientation = Eigen::Quaterniond(r).normalized();
}

Ray Camera::pixelRay(double x, double y, int width, int height) const {
  const double t = std::tan(fovYDegrees * kPi / 360.0);
  const double aspect = static_cast<double>(width) / std::max(height, 1);
  const double ndcX = 2.0 * x / std::max(width, 1) - 1.0;
  const double ndcY = 1.0 - 2.0 * y / std::max(height, 1);
  Ray ray;
  ray.origin = eye();
  ray.direction = (forward() + right() * (ndcX * t * aspect) + up() * (ndcY * t)).normalized();
  return ray;
}

bool setStandardView(Camera& camera, const std::string& name) {
  const Vec3 y = Vec3::UnitY(), z = Vec3::UnitZ();
  if (name == "+x") camera.lookAlong(-Vec3::UnitX(), y);
  else if (name == "-x") camera.lookAlong(Vec3::UnitX(), y);
  else if (name == "+y") camera.lookAlong(-y, -z);
  else if (name == "-y") camera.lookAlong(y, z);
  else if (name == "+z") camera.lookAlong(-z, y);
  else if (name == "-z") camera.lookAlong(z, y);
  else if (name == "iso") camera.lookAlong(-Vec3(0.6, 0.45, 1.0), y);
  else return false;
  return true;
}

void viewFromDirection(Camera& camera, const Vec3& d) {
  const Vec3 upHint = std::abs(d.normalized().y()) > 0.95 ? Vec3::UnitZ() : Vec3::UnitY();
  camera.lookAlong(-d, upHint);
}

nlohmann::json cameraToJson(const Camera& c) {
  const Eigen::Quaterniond& q = c.orientation;
  return {{"target", {c.target.x(), c.target.y(), c.target.z()}},
          {"distance", c.distance},
          {"orientation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"fov_y_degrees", c.fovYDegrees},
          {"scene_radius", c.sceneRadius}};
}

void cameraFromJson(const nlohmann::json& j, Camera& c) {
  if (j.contains("target")) c.target = Vec3(j["target"][0], j["target"][1], j["target"][2]);
  if (j.contains("distance")) c.distance = j["distance"];
  if (j.contains("orientation_wxyz")) {
    const auto& q = j["orientation_wxyz"];
    c.orientation = Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                                       q[3].get<double>()).normalized();
  }
  if (j.contains("fov_y_degrees")) c.fovYDegrees = j["fov_y_degrees"];
  if (j.contains("scene_radius")) c.sceneRadius = j["scene_radius"];
}

}  // namespace parting
