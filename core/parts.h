// From a labeling to parts: a part (segment C_i, Eq. 1) is an edge-connected
// component of faces that carry the same label. One label can give several
// parts (same direction, separate pieces).
#pragma once

#include "core/face_sets.h"
#include "core/mesh_topology.h"

#include <vector>

namespace parting {

struct Part {
  int label = -1;                 ///< candidate set the part's faces came from
  Vec3 direction = Vec3::UnitZ(); ///< fabrication direction (unit)
  std::vector<int> faces;         ///< sorted face indices
};

/// Parts ordered by decreasing face count (ties: smallest face index first),
/// with `facePart` set to each face's part index.
std::vector<Part> extractParts(const MeshTopology& topo, const std::vector<int>& labels,
                               const std::vector<CandidateSet>& sets, std::vector<int>* facePart);

/// The faces of `mesh` whose entry in `facePart` is `part`, in face order,
/// with vertices re-indexed in order of first use (the part_NN.obj layout).
TriMesh extractPartMesh(const TriMesh& mesh, const std::vector<int>& facePart, int part);

}  // namespace parting
