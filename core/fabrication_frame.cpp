#include "core/fabrication_frame.h"

#include "core/projection.h"

#include <Eigen/Eigenvalues>

#include <algorithm>

namespace parting {

Eigen::Matrix4d FabricationFrame::toInputMatrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 0) = x;
  m.block<3, 1>(0, 1) = y;
  m.block<3, 1>(0, 2) = z;
  m.block<3, 1>(0, 3) = origin;
  return m;
}

FabricationFrame fabricationFrame(const TriMesh& part, const Vec3& d) {
  const ProjectionFrame f = makeFrame(d);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Vec3& p : part.V) mean += f.project(p);
  mean /= std::max<size_t>(1, part.V.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Vec3& p : part.V) {
    const Eigen::Vector2d q = f.project(p) - mean;
    cov += q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d a = eig.eigenvectors().col(1);  // largest variance
  FabricationFrame frame;
  frame.z = f.d;
  frame.x = (a.x() * f.u + a.y() * f.v).normalized();
  frame.y = frame.z.cross(frame.x);
  if (part.V.empty()) return frame;
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Vec3& p : part.V) {
    const Vec3 q(frame.x.dot(p), frame.y.dot(p), frame.z.dot(p));
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  frame.origin = lo.x() * frame.x + lo.y() * frame.y + lo.z() * frame.z;
  frame.extent = hi - lo;
  return frame;
}

TriMesh toFrame(const TriMesh& mesh, const FabricationFrame& frame) {
  TriMesh out = mesh;
  for (Vec3& p : out.V) p = frame.toFrame(p);
  return out;
}

nlohmann::json frameToJson(const FabricationFrame& f) {
  const auto vec = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  const Eigen::Matrix4d m = f.toInputMatrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
  return {{"origin", vec(f.origin)}, {"x", vec(f.x)}, {"y", vec(f.y)}, {"z", vec(f.z)}, {"to_input", rows}};
}

}  // namespace parting
