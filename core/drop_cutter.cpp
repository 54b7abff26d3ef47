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

// Whether the vertical ray up from p meets triangle abc (p's xy in the
// triangle's projection, the triangle's height there at or above p). Faces
// with no projected area are left to their neighbours.
bool rayUpMeets(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec2 e1 = (b - a).head<2>(), e2 = (c - a).head<2>(), q = p.head<2>() - a.head<2>();
  const double det = e1.x() * e2.y() - e1.y() * e2.x();
  if (!(std::abs(det) > 0.0)) return false;
  const double s = (q.x() * e2.y() - q.y() * e2.x()) / det, t = (e1.x() * q.y() - e1.y() * q.x()) / det;
  return s >= 0.0 && t >= 0.0 && s + t <= 1.0 && a.z() + s * (b.z() - a.z()) + t * (c.z() - a.z()) >= p.z();
}

}  // namespace

// Region tests on the barycentric signs (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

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

int DropCutter::cellAt(double x, double y) const {
  if (cellFaces_.empty()) return -1;
  const double fx = std::floor((x - lo_.x()) / cellSize_), fy = std::floor((y - lo_.y()) / cellSize_);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < nx_ && fy < ny_)) return -1;
  return cell(static_cast<int>(fx), static_cast<int>(fy));
}

double DropCutter::intrusion(const Vec3& tip) const {
  const int c = cellAt(tip.x(), tip.y());
  if (c < 0) return -radius_;
  // The cell holds every face within the radius horizontally, so every face
  // closer than the radius and every face above the centre.
  const Vec3 centre = tip + Vec3(0.0, 0.0, radius_);
  double d2 = radius_ * radius_;
  bool under = false;
  for (int k = cellStart_[c]; k < cellStart_[c + 1]; ++k) {
    const Face& t = mesh_.F[cellFaces_[k]];
    const Vec3 &a = mesh_.V[t[0]], &b = mesh_.V[t[1]], &q = mesh_.V[t[2]];
    const Vec3 lo = a.cwiseMin(b).cwiseMin(q), hi = a.cwiseMax(b).cwiseMax(q);
    if (centre.x() < lo.x() || centre.x() > hi.x() || centre.y() < lo.y() || centre.y() > hi.y()) {
      // Not over or under the face: it only counts when closer than the best so far (its box is the first test).
      if ((centre.cwiseMax(lo).cwiseMin(hi) - centre).squaredNorm() >= d2) continue;
    } else {
      under = under || rayUpMeets(centre, a, b, q);
    }
    d2 = std::min(d2, (closestPointOnTriangle(centre, a, b, q) - centre).squaredNorm());
  }
  return under ? radius_ : radius_ - std::sqrt(d2);
}

double DropCutter::tipHeight(double x, double y) const {
  const int c = cellAt(x, y);
  if (c < 0) return kNone;
  double best = kNone;
  for (int k = cellStart_[c]; k < cellStart_[c + 1]; ++k)
    best = std::max(best, centreHeightOnTriangle(cellFaces_[k], x, y));
  return best == kNone ? kNone : best - radius_;
}

}  // namespace parting
