#include "core/mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <numeric>
#include <tuple>

namespace parting {

Vec3 faceAreaVector(const TriMesh& mesh, int f) {
  const Face& t = mesh.F[f];
  const Vec3& a = mesh.V[t[0]];
  return (mesh.V[t[1]] - a).cross(mesh.V[t[2]] - a);
}

Vec3 faceNormal(const TriMesh& mesh, int f) {
  const Vec3 n = faceAreaVector(mesh, f);
  const double len = n.norm();
  return len > 0.0 ? Vec3(n / len) : Vec3::Zero();
}

double faceArea(const TriMesh& mesh, int f) { return 0.5 * faceAreaVector(mesh, f).norm(); }

std::vector<Vec3> faceNormals(const TriMesh& mesh) {
  std::vector<Vec3> normals(mesh.F.size());
  for (int f = 0; f < mesh.numFaces(); ++f) normals[f] = faceNormal(mesh, f);
  return normals;
}

std::vector<double> faceAreas(const TriMesh& mesh) {
  std::vector<double> areas(mesh.F.size());
  for (int f = 0; f < mesh.numFaces(); ++f) areas[f] = faceArea(mesh, f);
  return areas;
}

std::array<Vec3, 2> boundingBox(const TriMesh& mesh) {
  if (mesh.V.empty()) return {Vec3::Zero(), Vec3::Zero()};
  Vec3 lo = mesh.V[0], hi = mesh.V[0];
  for (const Vec3& p : mesh.V) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

double boundingBoxDiagonal(const TriMesh& mesh) {
  const auto box = boundingBox(mesh);
  return (box[1] - box[0]).norm();
}

double signedVolume(const TriMesh& mesh) {
  double six_v = 0.0;
  for (const Face& t : mesh.F) six_v += mesh.V[t[0]].dot(mesh.V[t[1]].cross(mesh.V[t[2]]));
  return six_v / 6.0;
}

UnitTransform unitCubeTransform(const TriMesh& mesh) {
  const auto box = boundingBox(mesh);
  const double side = (box[1] - box[0]).maxCoeff();
  UnitTransform t;
  t.offset = box[0];
  t.scale = side > 0.0 ? 1.0 / side : 1.0;
  return t;
}

TriMesh transformed(const TriMesh& mesh, const UnitTransform& t, bool inverse) {
  TriMesh out = mesh;
  for (Vec3& p : out.V) p = inverse ? t.toInput(p) : t.toUnit(p);
  return out;
}

std::vector<Vec3> sampleSurface(const TriMesh& mesh, int count, std::vector<int>* faceOf) {
  std::vector<Vec3> out;
  if (faceOf) faceOf->clear();
  const std::vector<double> areas = faceAreas(mesh);
  double total = 0.0;
  for (double a : areas) total += a;
  if (!(total > 0.0) || count <= 0) return out;
  out.reserve(count + 1);
  const double step = total / count;
  double next = 0.5 * step, cumulative = 0.0;
  uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto uniform = [&state] {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return 0.05 + 0.9 * static_cast<double>(state >> 11) / static_cast<double>(1ull << 53);
  };
  for (int f = 0; f < mesh.numFaces(); ++f) {
    cumulative += areas[f];
    for (; next < cumulative; next += step) {
      const double s = std::sqrt(uniform()), t = uniform();
      const Vec3& a = mesh.V[mesh.F[f][0]];
      const Vec3& b = mesh.V[mesh.F[f][1]];
      const Vec3& c = mesh.V[mesh.F[f][2]];
      out.push_back((1.0 - s) * a + s * (1.0 - t) * b + s * t * c);
      if (faceOf) faceOf->push_back(f);
    }
  }
  return out;
}

TriMesh canonicalOrder(const TriMesh& m) {
  std::vector<int> order(m.V.size());
  std::iota(order.begin(), order.end(), 0);
  const auto lexicographic = [&](int a, int b) {
    const Vec3 &p = m.V[a], &q = m.V[b];
    return std::tie(p.x(), p.y(), p.z()) < std::tie(q.x(), q.y(), q.z());
  };
  std::stable_sort(order.begin(), order.end(), lexicographic);
  TriMesh out;
  out.V.reserve(m.V.size());
  std::vector<int> newIndex(m.V.size());
  for (size_t k = 0; k < order.size(); ++k) newIndex[order[k]] = static_cast<int>(k), out.V.push_back(m.V[order[k]]);
  out.F.reserve(m.F.size());
  for (const Face& t : m.F) {
    Face f = {newIndex[t[0]], newIndex[t[1]], newIndex[t[2]]};
    // Start at the smallest index; a rotation keeps the orientation.
    std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
    out.F.push_back(f);
  }
  std::sort(out.F.begin(), out.F.end());
  return out;
}

}  // namespace parting
