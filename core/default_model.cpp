#include "core/default_model.h"

#include <cmath>

namespace parting {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Tube radius along the ring: thick body (u near 0) tapering into a thin handle
// (u near pi); ribs around and along the tube make overhangs.
double tubeRadius(double u, double v) {
  const double body = std::pow(0.5 + 0.5 * std::cos(u), 2.0);
  const double base = 7.0 + 12.0 * body;
  const double ribs = 1.8 * body * std::sin(6.0 * v) * std::cos(5.0 * u);
  return base + ribs;
}

// Point on the surface for ring angle u and tube angle v, both in [0, 2 pi).
Vec3 surfacePoint(double u, double v) {
  const double ringRadius = 40.0;  // ring curvature radius stays above the tube radius: no self-intersection
  // The ring centre line, bent out of plane so the handle rises.
  const Vec3 centre(ringRadius * std::cos(u), 0.8 * ringRadius * std::sin(u), 6.0 * std::sin(2.0 * u));
  const Vec3 tangent = Vec3(-ringRadius * std::sin(u), 0.8 * ringRadius * std::cos(u), 12.0 * std::cos(2.0 * u)).normalized();
  const Vec3 up = Vec3::UnitZ();
  const Vec3 normal = (up - up.dot(tangent) * tangent).normalized();
  const Vec3 binormal = tangent.cross(normal);
  const double r = tubeRadius(u, v);
  return centre + r * (std::cos(v) * binormal + std::sin(v) * normal);
}

}  // namespace

TriMesh makeDefaultModel(const DefaultModelOptions& options) {
  const int nu = options.segmentsAround, nv = options.segmentsTube;
  TriMesh mesh;
  mesh.V.reserve(static_cast<size_t>(nu) * nv);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) mesh.V.push_back(surfacePoint(2.0 * kPi * i / nu, 2.0 * kPi * j / nv));
  auto id = [&](int i, int j) { return (i % nu) * nv + (j % nv); };
  mesh.F.reserve(static_cast<size_t>(nu) * nv * 2);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      mesh.F.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.F.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  // The (u, v) parametrisation's orientation depends on the frame's handedness:
  // make the normals point outward whatever it is.
  if (signedVolume(mesh) < 0.0)
    for (Face& f : mesh.F) std::swap(f[1], f[2]);
  return mesh;
}

}  // namespace parting
