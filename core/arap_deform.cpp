#include "core/arap_deform.h"

#include "core/errors.h"
#include "core/projection.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>

namespace parting {

Vec3 cotangentWeights(const Vec3& v0, const Vec3& v1, const Vec3& v2, double maxCotangent) {
  const Vec3* p[3] = {&v0, &v1, &v2};
  // |a x b| is twice the area for every corner; one value keeps the three
  // weights consistent. cot = cos/sin = (a.b) / |a x b|.
  const double twiceArea = (v1 - v0).cross(v2 - v0).norm();
  Vec3 w;
  for (int k = 0; k < 3; ++k) {
    const Vec3& o = *p[(k + 2) % 3];
    const double dot = (*p[k] - o).dot(*p[(k + 1) % 3] - o);
    const double cot = twiceArea > 0.0 ? dot / twiceArea : (dot > 0.0 ? maxCotangent : 0.0);
    w[k] = 0.5 * std::clamp(cot, 0.0, maxCotangent);
  }
  return w;
}

Eigen::Matrix3d closestRotation(const Eigen::Matrix3d& S) {
  if (S.isZero(0.0)) return Eigen::Matrix3d::Identity();
  // tr(R(q)^T S) = q^T N q for the unit quaternion q = (w, x, y, z) (Horn 1987),
  // so the best rotation is the eigenvector of N's largest eigenvalue. This
  // handles rank-deficient S and det S < 0 without special cases.
  Eigen::Matrix4d N;
  N(0, 0) = S(0, 0) + S(1, 1) + S(2, 2);
  N(1, 1) = S(0, 0) - S(1, 1) - S(2, 2);
  N(2, 2) = -S(0, 0) + S(1, 1) - S(2, 2);
  N(3, 3) = -S(0, 0) - S(1, 1) + S(2, 2);
  N(0, 1) = N(1, 0) = S(2, 1) - S(1, 2);
  N(0, 2) = N(2, 0) = S(0, 2) - S(2, 0);
  N(0, 3) = N(3, 0) = S(1, 0) - S(0, 1);
  N(1, 2) = N(2, 1) = S(0, 1) + S(1, 0);
  N(1, 3) = N(3, 1) = S(0, 2) + S(2, 0);
  N(2, 3) = N(3, 2) = S(1, 2) + S(2, 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(N);
  const Eigen::Vector4d q = eig.eigenvectors().col(3).normalized();
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
}

ArapTriangle makeArapTriangle(const Vec3& v0, const Vec3& v1, const Vec3& v2, double maxCotangent) {
  ArapTriangle t;
  const Vec3 e0 = v1 - v0, e1 = v2 - v1;
  t.l0 = e0.norm();
  t.t1 = t.l0 > 0.0 ? Vec3(e0 / t.l0) : Vec3::UnitX();
  const Vec3 nn = e0.cross(e1);  // = (v1 - v0) x (v2 - v0), the area vector
  const double len = nn.norm();
  // A degenerate rest triangle gets any normal orthogonal to t1; its edges
  // then have b = 0 and its rotation is as ambiguous as the SVD's.
  t.n = len > 0.0 ? Vec3(nn / len) : makeFrame(t.t1).u;
  const Vec3 t2 = t.n.cross(t.t1);
  t.a = t.t1.dot(e1);
  t.b = t2.dot(e1);
  t.w = cotangentWeights(v0, v1, v2, maxCotangent);
  return t;
}

namespace {

// S_t = sum_k w_k e'_k e_k^T in 3D, for the general fallback.
Eigen::Matrix3d triangleCovariance(const ArapTriangle& rest, const Vec3& f0, const Vec3& f1) {
  const Vec3 t2 = rest.n.cross(rest.t1);
  const Vec3 e0 = rest.l0 * rest.t1, e1 = rest.a * rest.t1 + rest.b * t2;
  const Vec3 e[3] = {e0, e1, -(e0 + e1)};
  const Vec3 f[3] = {f0, f1, -(f0 + f1)};
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) S.noalias() += rest.w[k] * f[k] * e[k].transpose();
  return S;
}

// The rotation of the local step for one triangle, as the images of the rest
// frame: img1 = R t1, img2 = R t2, imgN = R n. False for a degenerate deformed
// triangle, where the closed form does not apply.
bool rotatedFrame(const ArapTriangle& rest, const Vec3& f0, const Vec3& f1, Vec3& img1, Vec3& img2, Vec3& imgN) {
  const double m0 = f0.norm();
  const Vec3 nn = f0.cross(f1);
  const double nl = nn.norm();
  if (!(m0 > 0.0) || !(nl > 1e-15 * (m0 * m0 + f1.squaredNorm()))) return false;
  // Deformed frame (u1 along edge 0, u2, normal nd). In the two frames
  // S_t = T' M T^T with the 2x2 M = sum_k w_k x'_k x_k^T of 2D edge vectors.
  const Vec3 u1 = f0 / m0;
  Vec3 nd = nn / nl;
  Vec3 u2 = nd.cross(u1);
  const double a1 = u1.dot(f1), b1 = u2.dot(f1);
  const double ra[3] = {rest.l0, rest.a, -(rest.l0 + rest.a)}, rb[3] = {0.0, rest.b, -rest.b};
  const double da[3] = {m0, a1, -(m0 + a1)}, db[3] = {0.0, b1, -b1};
  double M00 = 0, M01 = 0, M10 = 0, M11 = 0;
  for (int k = 0; k < 3; ++k) {
    const double w = rest.w[k];
    M00 += w * da[k] * ra[k];
    M01 += w * da[k] * rb[k];
    M10 += w * db[k] * ra[k];
    M11 += w * db[k] * rb[k];
  }
  // max tr(R^T S) over SO(3) = nuclear norm of M. For det M >= 0 it is reached
  // with R n = n' and a 2D rotation; for an inverted triangle (det M < 0) with
  // R n = -n': flipping (u2, nd) turns that reflection into a rotation again.
  if (M00 * M11 - M01 * M10 < 0.0) {
    u2 = -u2;
    nd = -nd;
    M10 = -M10;
    M11 = -M11;
  }
  // The 2D rotation (c, s) maximizing tr(R2^T M) is parallel to (M00 + M11, M10 - M01).
  const double c = M00 + M11, s = M10 - M01, r = std::sqrt(c * c + s * s);
  if (!(r > 0.0)) return false;
  const double cs = c / r, sn = s / r;
  img1 = cs * u1 + sn * u2;
  img2 = cs * u2 - sn * u1;
  imgN = nd;
  return true;
}

// The rotation Q of Sec 6.3 that brings the normal image np to d.(Q np) = margin
// (identity when it is there already).
Eigen::Matrix3d marginRotation(const Vec3& np, const Vec3& d, double margin) {
  const double c = d.dot(np);
  if (c >= margin) return Eigen::Matrix3d::Identity();
  // Rotating n' about (n' x d) by phi moves it towards d along the great circle:
  // d.n'' = cos(alpha - phi) with alpha = angle(n', d). phi = alpha - acos(margin)
  // gives d.n'' = margin, the shortest such rotation (Eq. 15 for R's image of n).
  Vec3 axis = np.cross(d);
  const double s = axis.norm();
  axis = s > 1e-12 ? Vec3(axis / s) : makeFrame(d).u;
  const double phi = std::atan2(s, c) - std::acos(std::clamp(margin, -1.0, 1.0));
  return Eigen::AngleAxisd(phi, axis).toRotationMatrix();
}

}  // namespace

Eigen::Matrix3d bestTriangleRotation(const ArapTriangle& rest, const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  const Vec3 f0 = p1 - p0, f1 = p2 - p1;
  Vec3 img1, img2, imgN;
  if (!rotatedFrame(rest, f0, f1, img1, img2, imgN)) return closestRotation(triangleCovariance(rest, f0, f1));
  return img1 * rest.t1.transpose() + img2 * rest.n.cross(rest.t1).transpose() + imgN * rest.n.transpose();
}

Eigen::Matrix3d constrainRotation(const Eigen::Matrix3d& R, const Vec3& n, const Vec3& d, double margin) {
  const Vec3 np = R * n;
  if (d.dot(np) >= margin) return R;
  return marginRotation(np, d, margin) * R;
}

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Vertices that stay where they are: shared by two parts (Sec 6: fixed part
// boundaries keep (C2) and (C3) and decouple the parts), on the mesh boundary,
// or on a no-deformation face (Sec 5.3).
std::vector<char> fixedVertices(const TriMesh& mesh, const MeshTopology& topo, const std::vector<int>& facePart,
                                const std::vector<uint8_t>& noDeform) {
  std::vector<int> owner(mesh.V.size(), -1);
  std::vector<char> fixed(mesh.V.size(), 0);
  for (int f = 0; f < mesh.numFaces(); ++f)
    for (const int v : mesh.F[f]) {
      if (owner[v] < 0) owner[v] = facePart[f];
      else if (owner[v] != facePart[f]) fixed[v] = 1;
      if (!noDeform.empty() && noDeform[f]) fixed[v] = 1;
    }
  for (int e = 0; e < topo.numEdges(); ++e)
    if (topo.isBoundaryEdge(e)) fixed[topo.edgeVertices[e][0]] = fixed[topo.edgeVertices[e][1]] = 1;
  return fixed;
}

void validateInput(const TriMesh& mesh, const MeshTopology& topo, const std::vector<int>& facePart,
                   const std::vector<Vec3>& partDirection, const std::vector<uint8_t>& noDeform) {
  const int nf = mesh.numFaces();
  if (static_cast<int>(facePart.size()) != nf)
    throw InputError("deformParts: facePart has " + std::to_string(facePart.size()) + " entries for " +
                     std::to_string(nf) + " faces");
  if (static_cast<int>(topo.faceNeighbors.size()) != nf)
    throw InputError("deformParts: topology does not belong to the mesh");
  if (!noDeform.empty() && static_cast<int>(noDeform.size()) != nf)
    throw InputError("deformParts: noDeform has " + std::to_string(noDeform.size()) + " entries for " +
                     std::to_string(nf) + " faces");
  for (int f = 0; f < nf; ++f)
    if (facePart[f] < 0 || facePart[f] >= static_cast<int>(partDirection.size()))
      throw InputError("deformParts: face " + std::to_string(f) + " has part " + std::to_string(facePart[f]) +
                       ", but there are " + std::to_string(partDirection.size()) + " part directions");
  for (size_t p = 0; p < partDirection.size(); ++p)
    if (!partDirection[p].allFinite() || partDirection[p].norm() == 0.0)
      throw InputError("deformParts: part " + std::to_string(p) + " has no valid direction");
}

// One part's constrained ARAP problem: the rest triangles, the factored
// Laplacian on its free vertices and the per-corner right-hand side terms.
class PartSolver {
 public:
  PartSolver(const TriMesh& mesh, const MeshTopology& topo, const std::vector<int>& facePart,
             const std::vector<int>& facePosition, int part, std::vector<int> faces, const Vec3& d,
             const ArapOptions& options)
      : mesh_(mesh), topo_(topo), facePart_(facePart), facePosition_(facePosition), part_(part),
        faces_(std::move(faces)), d_(d), options_(options) {}

  /// Numbers the free vertices, builds and factors the system. False (and a
  /// message if it failed) when there is nothing to solve.
  bool setup(const std::vector<char>& fixed, std::vector<int>& localIndex, std::string* message);
  /// One local step and one global step; writes the free vertices of V.
  /// `last` keeps the rotated rest edges for residual().
  void iterate(std::vector<Vec3>& V, bool last);
  /// Eq. 13 for the current V and the rotations of the last local step.
  double residual(const std::vector<Vec3>& V) const;
  int freeCount() const { return static_cast<int>(free_.size()); }

 private:
  using RowVectors = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

  std::vector<int> pinnedVertices(const std::vector<char>& fixed) const;
  void assemble(const std::vector<int>& localIndex);
  void buildCorners(const std::vector<int>& localIndex);
  void localStep(const std::vector<Vec3>& V, bool last);
  void solve(const RowVectors& rhs, RowVectors& x) const;

  const TriMesh& mesh_;
  const MeshTopology& topo_;
  const std::vector<int>& facePart_;
  const std::vector<int>& facePosition_;  // per face: its index in its part's face list
  int part_;
  std::vector<int> faces_;  // sorted face ids of the part
  Vec3 d_;
  const ArapOptions& options_;
  std::vector<int> free_;                 // free vertex ids, ascending; local index = position
  std::vector<ArapTriangle> rest_;        // per part face
  std::vector<double> target_;            // per part face: the d.n' its rotation is constrained to
  std::vector<char> constrained_;         // per part face: constrained in the last local step
  std::vector<int> cornerStart_;          // per free vertex: its range in cornerTerm_
  std::vector<int> cornerSlot_;           // per part face corner (3 i + c): slot in cornerTerm_, -1 if fixed
  std::vector<Vec3> cornerTerm_;          // per slot: the face's term sum_k w_k R_t (v_i - v_k) of the RHS
  std::vector<std::array<Vec3, 2>> lastEdges_;  // per part face: R_t e_0, R_t e_1 of the last local step
  RowVectors fixedRhs_;                   // #free x 3: sum of w_ik p_k over fixed neighbours k
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
};

// A component of the part whose vertices are all free would float (the
// system is singular): pin its smallest vertex. Components are edge-connected
// face sets within the part.
std::vector<int> PartSolver::pinnedVertices(const std::vector<char>& fixed) const {
  std::vector<int> pinned;
  std::vector<char> seen(faces_.size(), 0);
  std::vector<int> stack;
  for (size_t seed = 0; seed < faces_.size(); ++seed) {
    if (seen[seed]) continue;
    seen[seed] = 1;
    stack.assign(1, faces_[seed]);
    bool anchored = false;
    int smallest = mesh_.F[faces_[seed]][0];
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (const int v : mesh_.F[f]) {
        anchored = anchored || fixed[v];
        smallest = std::min(smallest, v);
      }
      for (const int g : topo_.faceNeighbors[f])
        if (g >= 0 && facePart_[g] == part_ && !seen[facePosition_[g]]) {
          seen[facePosition_[g]] = 1;
          stack.push_back(g);
        }
    }
    if (!anchored) pinned.push_back(smallest);
  }
  std::sort(pinned.begin(), pinned.end());
  return pinned;
}

bool PartSolver::setup(const std::vector<char>& fixed, std::vector<int>& localIndex, std::string* message) {
  const std::vector<int> pinned = pinnedVertices(fixed);
  for (const int f : faces_)
    for (const int v : mesh_.F[f])
      if (!fixed[v] && localIndex[v] == -1 && !std::binary_search(pinned.begin(), pinned.end(), v)) {
        localIndex[v] = -2;  // seen; numbered below in ascending vertex order
        free_.push_back(v);
      }
  std::sort(free_.begin(), free_.end());
  for (size_t i = 0; i < free_.size(); ++i) localIndex[free_[i]] = static_cast<int>(i);
  if (free_.empty()) return false;

  rest_.resize(faces_.size());
  target_.assign(faces_.size(), options_.margin);
  constrained_.assign(faces_.size(), 0);
  lastEdges_.resize(faces_.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, faces_.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const Face& t = mesh_.F[faces_[i]];
      rest_[i] = makeArapTriangle(mesh_.V[t[0]], mesh_.V[t[1]], mesh_.V[t[2]], options_.maxCotangent);
    }
  });
  assemble(localIndex);
  if (solver_.info() != Eigen::Success) {
    *message = "the Laplacian of its " + std::to_string(free_.size()) + " free vertices could not be factored";
    return false;
  }
  buildCorners(localIndex);
  return true;
}

// Normal equations of Eq. 13 in the free vertices: for free i,
//   sum_{t, k} w_ik^t (p_i - p_k) = sum_{t, k} w_ik^t R_t (v_i - v_k),
// with the terms of fixed neighbours k moved to the right-hand side.
void PartSolver::assemble(const std::vector<int>& localIndex) {
  const int n = freeCount();
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(faces_.size() * 12);
  fixedRhs_ = RowVectors::Zero(n, 3);
  for (size_t i = 0; i < faces_.size(); ++i) {
    const Face& t = mesh_.F[faces_[i]];
    for (int k = 0; k < 3; ++k) {
      const double w = rest_[i].w[k];
      if (w == 0.0) continue;
      const int a = t[k], b = t[(k + 1) % 3];
      const int la = localIndex[a], lb = localIndex[b];
      if (la >= 0) {
        triplets.emplace_back(la, la, w);
        if (lb >= 0) triplets.emplace_back(la, lb, -w);
        else fixedRhs_.row(la) += w * mesh_.V[b].transpose();
      }
      if (lb >= 0) {
        triplets.emplace_back(lb, lb, w);
        if (la >= 0) triplets.emplace_back(lb, la, -w);
        else fixedRhs_.row(lb) += w * mesh_.V[a].transpose();
      }
    }
  }
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(triplets.begin(), triplets.end());
  solver_.compute(L);
}

// Slots of the per-corner right-hand side terms, grouped by free vertex so
// that the gather reads them contiguously and in a fixed order.
void PartSolver::buildCorners(const std::vector<int>& localIndex) {
  const int n = freeCount();
  cornerStart_.assign(n + 1, 0);
  for (const int f : faces_)
    for (const int v : mesh_.F[f])
      if (localIndex[v] >= 0) ++cornerStart_[localIndex[v] + 1];
  for (int i = 0; i < n; ++i) cornerStart_[i + 1] += cornerStart_[i];
  cornerTerm_.resize(cornerStart_[n]);
  cornerSlot_.assign(faces_.size() * 3, -1);
  std::vector<int> fill(cornerStart_.begin(), cornerStart_.end() - 1);
  for (size_t i = 0; i < faces_.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const int l = localIndex[mesh_.F[faces_[i]][c]];
      if (l >= 0) cornerSlot_[i * 3 + c] = fill[l]++;
    }
}

// Sec 6.3: the best rotation per face, constrained where it would violate
// (C1), with the target correction of ArapOptions::correction. Each face
// writes its right-hand side terms into its corners' slots.
void PartSolver::localStep(const std::vector<Vec3>& V, bool last) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, faces_.size(), 512), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const Face& t = mesh_.F[faces_[i]];
      const ArapTriangle& rest = rest_[i];
      const Vec3 f0 = V[t[1]] - V[t[0]], f1 = V[t[2]] - V[t[1]];
      Vec3 img1, img2, imgN;
      if (!rotatedFrame(rest, f0, f1, img1, img2, imgN)) {
        const Eigen::Matrix3d R = closestRotation(triangleCovariance(rest, f0, f1));
        img1 = R * rest.t1;
        img2 = R * rest.n.cross(rest.t1);
        imgN = R * rest.n;
      }
      const double c = d_.dot(imgN);
      if (constrained_[i] && c < options_.margin)
        target_[i] = std::min(target_[i] + options_.correction * (options_.margin - c), options_.maxTarget);
      constrained_[i] = c < target_[i];
      if (constrained_[i]) {
        const Eigen::Matrix3d Q = marginRotation(imgN, d_, target_[i]);
        img1 = Q * img1;
        img2 = Q * img2;
      }
      // R e_0 = l0 R t1, R e_1 = a R t1 + b R t2, R e_2 = -(R e_0 + R e_1).
      const Vec3 re[3] = {rest.l0 * img1, rest.a * img1 + rest.b * img2, -(rest.l0 + rest.a) * img1 - rest.b * img2};
      if (last) lastEdges_[i] = {re[0], re[1]};
      // Corner c (vertex i) is the start of edge c and the end of edge c + 2.
      for (int k = 0; k < 3; ++k) {
        const int slot = cornerSlot_[i * 3 + k];
        if (slot >= 0) cornerTerm_[slot] = rest.w[(k + 2) % 3] * re[(k + 2) % 3] - rest.w[k] * re[k];
      }
    }
  });
}

// x = L^-T D^-1 L^-1 P b for all three columns in one pass over the factor
// (Eigen's solve walks the factor once per column).
void PartSolver::solve(const RowVectors& rhs, RowVectors& x) const {
  const auto& L = solver_.matrixL().nestedExpression();
  const auto& D = solver_.vectorD();
  const auto& P = solver_.permutationP().indices();
  const int n = freeCount();
  RowVectors y(n, 3);
  for (int i = 0; i < n; ++i) y.row(P[i]) = rhs.row(i);
  for (int j = 0; j < n; ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, j); it; ++it) y.row(it.index()) -= it.value() * y.row(j);
  for (int j = 0; j < n; ++j) y.row(j) *= 1.0 / D[j];
  for (int j = n - 1; j >= 0; --j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, j); it; ++it) y.row(j) -= it.value() * y.row(it.index());
  x.resize(n, 3);
  for (int i = 0; i < n; ++i) x.row(i) = y.row(P[i]);
}

void PartSolver::iterate(std::vector<Vec3>& V, bool last) {
  localStep(V, last);
  // Global step: gather the right-hand side per free vertex in slot order,
  // so that the sums do not depend on the thread count.
  const int n = freeCount();
  RowVectors rhs(n, 3), x;
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 2048), [&](const tbb::blocked_range<int>& r) {
    for (int l = r.begin(); l != r.end(); ++l) {
      Vec3 b = fixedRhs_.row(l).transpose();
      for (int j = cornerStart_[l]; j < cornerStart_[l + 1]; ++j) b += cornerTerm_[j];
      rhs.row(l) = b.transpose();
    }
  });
  solve(rhs, x);
  for (int l = 0; l < n; ++l) V[free_[l]] = x.row(l).transpose();
}

double PartSolver::residual(const std::vector<Vec3>& V) const {
  std::vector<double> perFace(faces_.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, faces_.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const Face& t = mesh_.F[faces_[i]];
      const Vec3 re[3] = {lastEdges_[i][0], lastEdges_[i][1], -(lastEdges_[i][0] + lastEdges_[i][1])};
      double e = 0.0;
      for (int k = 0; k < 3; ++k) e += rest_[i].w[k] * (V[t[(k + 1) % 3]] - V[t[k]] - re[k]).squaredNorm();
      perFace[i] = e;
    }
  });
  double sum = 0.0;  // serial: the same order for any thread count
  for (const double e : perFace) sum += e;
  return sum;
}

int countViolations(const TriMesh& mesh, const std::vector<Vec3>& V, const std::vector<int>& facePart,
                    const std::vector<Vec3>& directions, double tolerance) {
  int count = 0;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Face& t = mesh.F[f];
    const Vec3 a = (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]);
    count += violatesC1(directions[facePart[f]], a, tolerance);
  }
  return count;
}

}  // namespace

ArapResult deformParts(const TriMesh& mesh, const MeshTopology& topo, const std::vector<int>& facePart,
                       const std::vector<Vec3>& partDirection, const std::vector<uint8_t>& noDeform,
                       const ArapOptions& options, const Progress& progress) {
  const Clock::time_point start = Clock::now();
  validateInput(mesh, topo, facePart, partDirection, noDeform);
  ArapResult result;
  result.V = mesh.V;
  std::vector<Vec3> directions(partDirection.size());
  for (size_t p = 0; p < partDirection.size(); ++p) directions[p] = partDirection[p].normalized();

  // Faces per part, and whether the part has anything to fix: a part without
  // violating faces does not move at all (its residual is exactly 0).
  const int numParts = static_cast<int>(partDirection.size());
  std::vector<std::vector<int>> partFaces(numParts);
  std::vector<int> facePosition(mesh.F.size());
  std::vector<char> violating(numParts, 0);
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const int p = facePart[f];
    facePosition[f] = static_cast<int>(partFaces[p].size());
    partFaces[p].push_back(f);
    if (violatesC1(directions[p], faceAreaVector(mesh, f), options.tolerance)) {
      violating[p] = 1;
      ++result.violatingBefore;
    }
  }
  progress.report("arap", 0.0);

  const std::vector<char> fixed = fixedVertices(mesh, topo, facePart, noDeform);
  std::vector<std::unique_ptr<PartSolver>> solvers;
  std::vector<int> solverPart;
  for (int p = 0; p < numParts; ++p)
    if (violating[p] && options.iterations > 0) {
      solvers.push_back(
          std::make_unique<PartSolver>(mesh, topo, facePart, facePosition, p, std::move(partFaces[p]), directions[p], options));
      solverPart.push_back(p);
    }
  std::vector<int> localIndex(mesh.V.size(), -1);  // each part writes only its own free vertices
  std::vector<char> ready(solvers.size(), 0);
  std::vector<std::string> messages(solvers.size());
  tbb::parallel_for(size_t(0), solvers.size(), [&](size_t s) {
    progress.checkCancel();
    ready[s] = solvers[s]->setup(fixed, localIndex, &messages[s]);
  });
  for (size_t s = 0; s < solvers.size(); ++s) {
    if (!messages[s].empty()) result.warnings.push_back("part " + std::to_string(solverPart[s]) + ": " + messages[s]);
    if (ready[s]) {
      ++result.deformedParts;
      result.freeVertices += solvers[s]->freeCount();
    }
  }
  result.secondsSetup = secondsSince(start);

  // Sec 6.4: alternate local and global steps; parts are independent (their
  // free vertices are disjoint and fixed vertices never move).
  const Clock::time_point iterStart = Clock::now();
  for (int it = 0; it < options.iterations && result.deformedParts > 0; ++it) {
    progress.checkCancel();
    tbb::parallel_for(size_t(0), solvers.size(), [&](size_t s) {
      if (ready[s]) solvers[s]->iterate(result.V, it + 1 == options.iterations);
    });
    progress.report("arap", double(it + 1) / options.iterations);
  }
  result.partResidual.assign(numParts, 0.0);
  for (size_t s = 0; s < solvers.size(); ++s)
    if (ready[s]) {
      result.partResidual[solverPart[s]] = solvers[s]->residual(result.V);
      result.residual += result.partResidual[solverPart[s]];
    }
  result.secondsIterations = secondsSince(iterStart);

  result.violatingAfter = countViolations(mesh, result.V, facePart, directions, options.tolerance);
  for (int v = 0; v < mesh.numVertices(); ++v)
    result.maxDisplacement = std::max(result.maxDisplacement, (result.V[v] - mesh.V[v]).norm());
  result.seconds = secondsSince(start);
  return result;
}

}  // namespace parting
