#include "core/drop_cutter.h"

#include <algorithm>
#include <cmath>

namespace parting {

namespace {

constexpr double kNone = -std::numeric_limits<double>::infinity();

// Centre height of a ball of radius r at (x, y) touching point v; kNone when
// v is farther than r horizontally.
double onVertex(const Vec3& v, double x, double y, double r) {
  const double d2 = (v.x() - x) * (v.x() - x) + (v.y() - y) * (v.y() - y);
  return d2 <= r * r ? v.z() + std::sqrt(r * r - d2) : kNone;
}

// Centre height of the ball touching the segment ab in its interior: the
// higher root z of dist((x, y, z), line ab) = r, kept when the closest line
// point lies on the segment (the ends are the vertex case).
double onEdge(const Vec3& a, const Vec3& b, double x, double y, double r) {
  const Vec3 u = b - a;
  const double L2 = u.squaredNorm();
  const double A = 1.0 - u.z() * u.z() / L2;  // 0 for a vertical edge: its ends decide
  if (!(L2 > 0.0) || A < 1e-12) return kNone;
  const double wx = x - a.x(), wy = y - a.y();
  const double k = wx * u.x() + wy * u.y();
  // |w|^2 - (w.u)^2/L2 = r^2 with w = (wx, wy, s), s = z - a.z:
  const double B = -2.0 * k * u.z() / L2;
  const double C = wx * wx + wy * wy - k * k / L2 - r * r;
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0) return kNone;
  const double s = (-B + std::sqrt(disc)) / (2.0 * A);
  const double t = (k + s * u.z()) / L2;
  return t >= 0.0 && t <= 1.0 ? a.z() + s : kNone;
}

}  // namespace

DropCutter::DropCutter(const TriMesh& surface, double radius) : mesh_(surface), radius_(radius) {
  const int nf = surface.numFaces();
  normals_ = faceNormals(surface);
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  double edgeSum = 0.0;
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = surface.V[surface.F[f][k]];
      lo = lo.cwiseMin(p.head<2>()), hi = hi.cwiseMax(p.head<2>());
      edgeSum += (p - surface.V[surface.F[f][(k + 1) % 3]]).head<2>().norm();
    }
  if (nf == 0) {
    cellStart_.assign(2, 0);
    return;
  }
  lo -= Vec2::Constant(radius), hi += Vec2::Constant(radius);
  // Cells about the radius (or the mean edge, if larger), at most ~4M cells.
  const double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  cellSize_ = std::max({radius, edgeSum / (3.0 * nf), extent / 2048.0, 1e-300});
  lo_ = lo;
  nx_ = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cellSize_)));
  ny_ = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cellSize_)));
  // Counting sort of (cell, face) pairs: each face goes to every cell its xy
  // box grown by the radius touches, so a query looks at one cell only.
  std::vector<std::array<int, 4>> boxes(nf);
  for (int f = 0; f < nf; ++f) {
    Vec2 a(1e300, 1e300), b(-1e300, -1e300);
    for (int k = 0; k < 3; ++k) a = a.cwiseMin(surface.V[surface.F[f][k]].head<2>()), b = b.cwiseMax(surface.V[surface.F[f][k]].head<2>());
    const auto index = [&](double v, double o, int n) {
      return std::clamp(static_cast<int>(std::floor((v - o) / cellSize_)), 0, n - 1);
    };
    boxes[f] = {index(a.x() - radius, lo.x(), nx_), index(a.y() - radius, lo.y(), ny_),
                index(b.x() + radius, lo.x(), nx_), index(b.y() + radius, lo.y(), ny_)};
  }
  cellStart_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
  for (const auto& bx : boxes)
    for (int j = bx[1]; j <= bx[3]; ++j)
      for (int i = bx[0]; i <= bx[2]; ++i) ++cellStart_[cell(i, j) + 1];
  for (size_t c = 1; c < cellStart_.size(); ++c) cellStart_[c] += cellStart_[c - 1];
  cellFaces_.resize(cellStart_.back());
  std::vector<int> fill(cellStart_.begin(), cellStart_.end() - 1);
  for (int f = 0; f < nf; ++f)
    for (int j = boxes[f][1]; j <= boxes[f][3]; ++j)
      for (int i = boxes[f][0]; i <= boxes[f][2]; ++i) cellFaces_[fill[cell(i, j)]++] = f;
}

double DropCutter::centreHeightOnTriangle(int f, double x, double y) const {
  const double r = radius_;
  const Vec3& a = mesh_.V[mesh_.F[f][0]];
  const Vec3& b = mesh_.V[mesh_.F[f][1]];
  const Vec3& c = mesh_.V[mesh_.F[f][2]];
  double best = std::max({onVertex(a, x, y, r), onVertex(b, x, y, r), onVertex(c, x, y, r)});
  best = std::max({best, onEdge(a, b, x, y, r), onEdge(b, c, x, y, r), onEdge(c, a, x, y, r)});
  // Face: the contact point is (x, y) - r n_xy; it counts when it lies in the
  // face's projection (barycentric coordinates >= 0). Faces with n_z <= 0
  // (vertical) are touched at their edges.
  const Vec3& n = normals_[f];
  if (n.z() > 1e-12) {
    const Vec2 p(x - r * n.x(), y - r * n.y());
    const Vec2 e1 = (b - a).head<2>(), e2 = (c - a).head<2>(), q = p - a.head<2>();
    const double det = e1.x() * e2.y() - e1.y() * e2.x();
    if (std::abs(det) > 0.0) {
      const double s = (q.x() * e2.y() - q.y() * e2.x()) / det, t = (e1.x() * q.y() - e1.y() * q.x()) / det;
      if (s >= 0.0 && t >= 0.0 && s + t <= 1.0) {
        const double pz = a.z() + s * (b.z() - a.z()) + t * (c.z() - a.z());
        best = std::max(best, pz + r * n.z());
      }
    }
  }
  return best;
}

double DropCutter::tipHeight(double x, double y) const {
  if (cellFaces_.empty()) return kNone;
  const int i = static_cast<int>(std::floor((x - lo_.x()) / cellSize_));
  const int j = static_cast<int>(std::floor((y - lo_.y()) / cellSize_));
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return kNone;
  double best = kNone;
  const int c = cell(i, j);
  for (int k = cellStart_[c]; k < cellStart_[c + 1]; ++k)
    best = std::max(best, centreHeightOnTriangle(cellFaces_[k], x, y));
  return best == kNone ? kNone : best - radius_;
}

}  // namespace parting
