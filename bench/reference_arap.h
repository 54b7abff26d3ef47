// A plain reference for core/arap_deform.h, for the benchmark and the tests:
// the same energy (Eq. 13), the same fixed vertices, weights and constrained
// rotations (Sec 6.3), but per-face rotations from a general SVD
// (Eigen::JacobiSVD), straightforward scatter assembly and everything serial.
// deformParts must agree with it to round-off (the benchmark checks 1e-6).
#pragma once

#include "core/arap_deform.h"

namespace parting {

/// Same contract and result as deformParts (core/arap_deform.h), computed serially.
ArapResult referenceDeformParts(const TriMesh& mesh, const MeshTopology& topo, const std::vector<int>& facePart,
                                const std::vector<Vec3>& partDirection, const std::vector<uint8_t>& noDeform,
                                const ArapOptions& options = {}, const Progress& progress = {});

/// U diag(1, 1, det(U V^T)) V^T for S = U Sigma V^T (Eigen::JacobiSVD): the
/// closest rotation, the answer core's closestRotation must reproduce.
Eigen::Matrix3d referenceClosestRotation(const Eigen::Matrix3d& S);

}  // namespace parting
