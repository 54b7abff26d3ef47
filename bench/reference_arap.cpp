#include "bench/reference_arap.h"

#include <Eigen/SVD>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <chrono>

namespace parting {

Eigen::Matrix3d referenceClosestRotation(const Eigen::Matrix3d& S) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  if ((U * V.transpose()).determinant() < 0.0) U.col(2) = -U.col(2);  // the smallest singular value
  return U * V.transpose();
}

namespace {

// Connected face components of one part without any fixed vertex get their
// smallest vertex pinned (same rule as deformParts).
void pinFloatingComponents(const TriMesh& mesh, const MeshTopology& topo, const std::vector<int>& facePart, int part,
                           std::vector<char>& fixed) {
  std::vector<char> seen(mesh.F.size(), 0);
  for (int seed = 0; seed < mesh.numFaces(); ++seed) {
    if (facePart[seed] != part || seen[seed]) continue;
    std::vector<int> stack{seed}, component;
    seen[seed] = 1;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      component.push_back(f);
      for (const int g : topo.faceNeighbors[f])
        if (g >= 0 && facePart[g] == part && !seen[g]) {
          seen[g] = 1;
          stack.push_back(g);
        }
    }
    bool anchored = false;
    int smallest = mesh.numVertices();
    for (const int f : component)
      for (const int v : mesh.F[f]) {
        anchored = anchored || fixed[v];
        smallest = std::min(smallest, v);
      }
    if (!anchored) fixed[smallest] = 1;
  }
}

double solvePart(const TriMesh& mesh, const std::vector<int>& faces, const Vec3& d, const std::vector<char>& fixed,
                 const ArapOptions& options, std::vector<Vec3>& V, int* freeCount) {
  std::vector<int> local(mesh.V.size(), -1), freeVertices;
  for (const int f : faces)
    for (const int v : mesh.F[f])
      if (!fixed[v]) freeVertices.push_back(v);
  std::sort(freeVertices.begin(), freeVertices.end());
  freeVertices.erase(std::unique(freeVertices.begin(), freeVertices.end()), freeVertices.end());
  const int n = static_cast<int>(freeVertices.size());
  *freeCount = n;
  if (n == 0) return 0.0;
  for (int i = 0; i < n; ++i) local[freeVertices[i]] = i;

  std::vector<Vec3> weights(faces.size());
  std::vector<Eigen::Triplet<double>> triplets;
  for (size_t i = 0; i < faces.size(); ++i) {
    const Face& t = mesh.F[faces[i]];
    weights[i] = cotangentWeights(mesh.V[t[0]], mesh.V[t[1]], mesh.V[t[2]], options.maxCotangent);
    for (int k = 0; k < 3; ++k) {
      const int a = local[t[k]], b = local[t[(k + 1) % 3]];
      const double w = weights[i][k];
      if (a >= 0) triplets.emplace_back(a, a, w);
      if (b >= 0) triplets.emplace_back(b, b, w);
      if (a >= 0 && b >= 0) {
        triplets.emplace_back(a, b, -w);
        triplets.emplace_back(b, a, -w);
      }
    }
  }
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(triplets.begin(), triplets.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
  if (solver.info() != Eigen::Success) return 0.0;

  std::vector<Eigen::Matrix3d> rotations(faces.size());
  Eigen::VectorXd target = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(faces.size()), options.margin);
  std::vector<char> constrained(faces.size(), 0);
  for (int it = 0; it < options.iterations; ++it) {
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 3);
    for (size_t i = 0; i < faces.size(); ++i) {
      const Face& t = mesh.F[faces[i]];
      Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        S += weights[i][k] * (V[b] - V[a]) * (mesh.V[b] - mesh.V[a]).transpose();
      }
      // The constrained local step with deformParts' target correction.
      const Vec3 n0 = faceNormal(mesh, faces[i]);
      rotations[i] = referenceClosestRotation(S);
      const double c = d.dot(rotations[i] * n0);
      if (constrained[i] && c < options.margin)
        target[i] = std::min(target[i] + options.correction * (options.margin - c), options.maxTarget);
      constrained[i] = c < target[i];
      if (constrained[i]) rotations[i] = constrainRotation(rotations[i], n0, d, target[i]);
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        const Vec3 r = weights[i][k] * rotations[i] * (mesh.V[a] - mesh.V[b]);
        if (local[a] >= 0) {
          rhs.row(local[a]) += r.transpose();
          if (local[b] < 0) rhs.row(local[a]) += weights[i][k] * V[b].transpose();
        }
        if (local[b] >= 0) {
          rhs.row(local[b]) -= r.transpose();
          if (local[a] < 0) rhs.row(local[b]) += weights[i][k] * V[a].transpose();
        }
      }
    }
    const Eigen::MatrixXd x = solver.solve(rhs);
    for (int i = 0; i < n; ++i) V[freeVertices[i]] = x.row(i).transpose();
  }
  double residual = 0.0;
  for (size_t i = 0; i < faces.size() && options.iterations > 0; ++i) {
    const Face& t = mesh.F[faces[i]];
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      residual += weights[i][k] * (V[b] - V[a] - rotations[i] * (mesh.V[b] - mesh.V[a])).squaredNorm();
    }
  }
  return residual;
}

}  // namespace

ArapResult referenceDeformParts(const TriMesh& mesh, const MeshTopology& topo, const std::vector<int>& facePart,
                                const std::vector<Vec3>& partDirection, const std::vector<uint8_t>& noDeform,
                                const ArapOptions& options, const Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  ArapResult result;
  result.V = mesh.V;
  const int numParts = static_cast<int>(partDirection.size());
  std::vector<std::vector<int>> partFaces(numParts);
  for (int f = 0; f < mesh.numFaces(); ++f) partFaces[facePart[f]].push_back(f);

  std::vector<char> fixed(mesh.V.size(), 0);
  std::vector<int> owner(mesh.V.size(), -1);
  for (int f = 0; f < mesh.numFaces(); ++f)
    for (const int v : mesh.F[f]) {
      if (owner[v] >= 0 && owner[v] != facePart[f]) fixed[v] = 1;
      owner[v] = facePart[f];
      if (!noDeform.empty() && noDeform[f]) fixed[v] = 1;
    }
  for (int e = 0; e < topo.numEdges(); ++e)
    if (topo.isBoundaryEdge(e)) fixed[topo.edgeVertices[e][0]] = fixed[topo.edgeVertices[e][1]] = 1;

  for (int p = 0; p < numParts; ++p) {
    progress.checkCancel();
    const Vec3 d = partDirection[p].normalized();
    int violating = 0;
    for (const int f : partFaces[p]) violating += violatesC1(d, faceAreaVector(mesh, f), options.tolerance);
    result.violatingBefore += violating;
    if (violating == 0 || options.iterations <= 0) continue;
    pinFloatingComponents(mesh, topo, facePart, p, fixed);
    int freeCount = 0;
    result.residual += solvePart(mesh, partFaces[p], d, fixed, options, result.V, &freeCount);
    if (freeCount > 0) ++result.deformedParts;
    result.freeVertices += freeCount;
  }
  TriMesh after = mesh;
  after.V = result.V;
  for (int f = 0; f < mesh.numFaces(); ++f)
    result.violatingAfter +=
        violatesC1(partDirection[facePart[f]].normalized(), faceAreaVector(after, f), options.tolerance);
  for (int v = 0; v < mesh.numVertices(); ++v)
    result.maxDisplacement = std::max(result.maxDisplacement, (result.V[v] - mesh.V[v]).norm());
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace parting
