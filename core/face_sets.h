// Candidate face sets L_j (Sec 4, 4.1, 5): per sampled direction, the
// edge-connected components of faces satisfying (C1), grown by the
// gamma-relaxation, with the faces that may never lie on a seam marked.
// Every set is one label of the segmentation (Eq. 3: L(f) = {j | f in L_j}).
#pragma once

#include "core/mesh.h"
#include "core/mesh_topology.h"
#include "core/progress.h"

#include <cstdint>
#include <vector>

namespace parting {

/// Per-entry flags of a candidate set.
enum SetFaceFlag : uint8_t {
  kFlipped = 1,   ///< absorbed by the gamma-relaxation with d.n < 0: violates (C1), deformation must fix it
  kOccluded = 2,  ///< overlaps another face of the same set in the projection along d (Sec 5)
};

/// One candidate set L_j: a direction and the faces that may take its label.
struct CandidateSet {
  Vec3 direction = Vec3::UnitZ();   ///< unit fabrication direction d(L_j), unit-cube frame
  std::vector<int> faces;           ///< sorted face indices
  std::vector<uint8_t> flags;       ///< per entry of `faces`: SetFaceFlag bits
  double area = 0.0;                ///< surface area of the set (unit-cube units)

  /// True when the face at entry i may not carry a seam edge under this label (Eq. 7).
  bool noSeam(size_t i) const { return flags[i] != 0; }
};

struct FaceSetOptions {
  double gamma = 0.05;          ///< Sec 4.1: max projected area of an absorbed complement component (unit-cube units)
  bool deduplicate = true;      ///< drop sets identical to another set (keep the best-fitting direction)
};

/// Candidate sets for the given directions, before occlusion marking (only
/// kFlipped is set). `normals` and `areas` are the unit-cube mesh's per-face
/// values. Directions are processed in parallel; the result does not depend on
/// the thread count. Throws Cancelled if progress.cancel is raised.
std::vector<CandidateSet> buildCandidateSets(const TriMesh& mesh, const MeshTopology& topo,
                                             const std::vector<Vec3>& directions, const FaceSetOptions& options = {},
                                             const Progress& progress = {});

}  // namespace parting
