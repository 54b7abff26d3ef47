// Constrained as-rigid-as-possible deformation of the parts (Sec 6, after
// Sorkine & Alexa 2007 with per-face rotations): each part is deformed on its
// own with its boundary fixed, so that its faces satisfy (C1) for the part's
// direction while the shape stays as rigid as possible (Eq. 13).
//
// Per part, alternating (Sec 6.4):
//  * local step: per face the rotation R_t closest to the deformation of its
//    edges (Eq. 11, the polar factor of S_t = sum_k w_k e'_k e_k^T; S_t has
//    rank 2, so it is closed form, see bestTriangleRotation). If it turns the
//    normal so that d.(R_t n_t) < margin, R_t is composed with the shortest
//    rotation that brings the normal back to d.n' = margin (Sec 6.3, Eq. 15).
//  * global step: minimize Eq. 13 over the free vertices for fixed rotations,
//    a Laplacian system factored once per part (its matrix only depends on the
//    rest shape and on which vertices are fixed) and solved for the 3
//    coordinates in one pass over the factor.
// The constraint acts on the rotation R'_t, not on the triangle the global step
// fits to it (the approximation Sec 6.3 points out): with the plain rule a
// constrained face settles somewhat below its target, pulled back by its
// unconstrained neighbours (a leaning bump: 22 violating faces -> 20 after 10
// iterations). So a face that was constrained and still comes out below the
// margin raises its own target by the shortfall, a dual-ascent step on its
// multiplier lambda_t of Eq. 14 (same bump: 22 -> 2; ArapOptions::correction).
#pragma once

#include "core/mesh.h"
#include "core/mesh_topology.h"
#include "core/progress.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace parting {

struct ArapOptions {
  int iterations = 10;        ///< Sec 7: local/global iterations (each: rotations, then one linear solve)
  double margin = 1e-3;       ///< Sec 6.3 target d.n' for constrained faces (unit normals): a little inside (C1)
  double tolerance = 1e-9;    ///< a face violates (C1) when d.n < -tolerance*|n| (the checker's test); parts
                              ///< without violating faces are not touched at all
  double correction = 1.0;    ///< gain of the target correction (0 = off): a face constrained in the last local
                              ///< step whose fitted normal is still below margin raises its own target by the
                              ///< shortfall times this gain, see deformParts
  double maxTarget = 0.5;     ///< cap of a face's raised target d.n' (0.5 = 60 deg from d)
  double maxCotangent = 1e3;  ///< cotangents are clamped to [0, maxCotangent] (angle >= ~0.06 deg): obtuse angles
                              ///< would give negative weights (indefinite system), slivers unbounded ones
};

struct ArapResult {
  std::vector<Vec3> V;            ///< #V deformed positions, whole mesh (bit-identical where nothing moved)
  double residual = 0.0;          ///< Eq. 13 after the last global step with the last rotations, summed over parts
  std::vector<double> partResidual;  ///< per part: its share of `residual` (0 for parts that were not solved)
  int violatingBefore = 0;        ///< faces violating (C1) for their part's direction in the input
  int violatingAfter = 0;         ///< faces violating (C1) for their part's direction after deformation
  int deformedParts = 0;          ///< parts that had violating faces and free vertices, i.e. that were solved
  int freeVertices = 0;           ///< vertices solved for, summed over the deformed parts
  double maxDisplacement = 0.0;   ///< largest |v' - v| (mesh units)
  double secondsSetup = 0.0;      ///< wall time of classification, assembly and factorization
  double secondsIterations = 0.0; ///< wall time of the local/global iterations
  double seconds = 0.0;           ///< wall time of the whole call
  std::vector<std::string> warnings;  ///< one line each, e.g. a part whose system could not be factored
};

/// Deforms every part that has faces violating (C1) (Sec 6). `mesh` is the
/// unit-cube mesh (Sec 8.1), `facePart[f]` the part of face f (0..#parts-1),
/// `partDirection[p]` the fabrication direction of part p (normalized here),
/// `noDeform` per face 1 = its vertices stay fixed (Sec 5.3; may be empty).
/// Fixed vertices: those shared by faces of two parts, those on the mesh
/// boundary (they bound the part's projection) and those of no-deformation
/// faces; a part component with none gets its smallest vertex index pinned so
/// that its system is definite. Parts are solved in parallel; the result does
/// not depend on the thread count. Throws InputError on inconsistent sizes or
/// part ids, Cancelled when progress.cancel is raised.
ArapResult deformParts(const TriMesh& mesh, const MeshTopology& topo, const std::vector<int>& facePart,
                       const std::vector<Vec3>& partDirection, const std::vector<uint8_t>& noDeform,
                       const ArapOptions& options = {}, const Progress& progress = {});

/// True when a face with area vector `a` violates (C1) for unit direction d:
/// d.a < -tolerance*|a|.
inline bool violatesC1(const Vec3& d, const Vec3& a, double tolerance = 1e-9) {
  return d.dot(a) < -tolerance * a.norm();
}

/// Per-triangle cotangent weights of Eq. 13: entry k belongs to edge k (vertex
/// k to vertex k+1) and is half the cotangent of the angle opposite it,
/// clamped to [0, maxCotangent / 2] (see ArapOptions::maxCotangent).
Vec3 cotangentWeights(const Vec3& v0, const Vec3& v1, const Vec3& v2, double maxCotangent = 1e3);

/// The rotation (det +1) closest to S in the Frobenius norm, i.e. maximizing
/// tr(R^T S): U diag(1, 1, det(U V^T)) V^T for S = U Sigma V^T. General 3x3
/// (any rank, either sign of det), via Horn's quaternion form: the dominant
/// eigenvector of a symmetric 4x4 matrix built from S. Identity for S = 0.
Eigen::Matrix3d closestRotation(const Eigen::Matrix3d& S);

/// Rest state of one triangle for the local step, in its own orthonormal frame
/// (t1 along edge 0, n the unit normal): edge 0 = (l0, 0), edge 1 = (a, b),
/// edge 2 = -(edge 0 + edge 1) in (t1, t2 = n x t1) coordinates.
struct ArapTriangle {
  Vec3 t1 = Vec3::UnitX();  ///< unit direction of edge 0 (vertex 0 -> 1)
  Vec3 n = Vec3::UnitZ();   ///< unit rest normal
  double l0 = 0, a = 0, b = 0;  ///< edge coordinates in the rest frame (see above)
  Vec3 w = Vec3::Zero();    ///< cotangent weights per edge (cotangentWeights)
};

/// The rest state of triangle (v0, v1, v2) with weights clamped by maxCotangent.
ArapTriangle makeArapTriangle(const Vec3& v0, const Vec3& v1, const Vec3& v2, double maxCotangent = 1e3);

/// The ARAP local step (Eq. 11) for one triangle deformed to (p0, p1, p2): the
/// rotation maximizing tr(R^T S_t), S_t = sum_k w_k e'_k e_k^T. S_t has rank 2
/// (its null vectors are n and n'), so the answer is closed form: the 2D polar
/// angle of S_t in the two triangle planes, and n -> n' (or -n' for an inverted
/// triangle, where that is the optimum). Falls back to closestRotation for a
/// degenerate deformed triangle. Equals the SVD answer up to round-off.
Eigen::Matrix3d bestTriangleRotation(const ArapTriangle& rest, const Vec3& p0, const Vec3& p1, const Vec3& p2);

/// Sec 6.3: if d.(R n) < margin, returns Q R with Q the shortest rotation, about
/// the axis (R n) x d, that brings R n to d.(Q R n) = margin; otherwise R. The
/// angle is acos(d.n') - acos(margin) (the printed formula is garbled). n and d
/// unit. For R n = -d the axis is the frame's first axis (makeFrame(d).u).
Eigen::Matrix3d constrainRotation(const Eigen::Matrix3d& R, const Vec3& n, const Vec3& d, double margin);

}  // namespace parting
