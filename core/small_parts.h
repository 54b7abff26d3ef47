// Small parts offered to a neighbour. A labeling of least energy (Eq. 5) can
// leave parts of a few faces where three labels meet at a silhouette: the
// faces lie outside one neighbour's candidate set (they lean back under its
// direction by more than the gamma-relaxation admits, Sec 4.1) and are
// flagged in the other's (Eq. 7 forbids them on a seam there), so no
// expansion moves them; and the label cost does not see them, as their label
// is used elsewhere. Leaning back a little is what the deformation (Sec 6)
// removes, so such a part is offered to the neighbour under whose direction
// it leans back least. An offer only proposes: pipeline.cpp's
// absorbSmallParts deforms the result and keeps an offer only where the
// absorbing part passes (C1), (C2) (and C4) and stays near its input.
#pragma once

#include "core/mesh.h"
#include "core/mesh_topology.h"
#include "core/parts.h"

#include <cstdint>
#include <vector>

namespace parting {

struct SmallPartOptions {
  double maxAreaShare = 0.01;  ///< parts with at most this share of the surface area are offered;
                               ///< larger parts receive (a small part never receives)
};

/// One offer: part `part` joins its neighbour `into` (ids of the parts given).
struct Absorption {
  int part = -1;
  int into = -1;
  bool operator==(const Absorption& o) const { return part == o.part && into == o.into; }
};

/// An offer for each small part that has a large neighbour it was not
/// refused by: the neighbour under whose direction the part leans back least
/// (area-weighted sum of max(0, -d.n)), the longer shared seam on a tie.
/// At most one offer per receiving part: the smallest part's (the rest wait
/// for a later call). Parts with a face in `fixed` (no-deformation faces: they could not be
/// made to face forward) and parts listed in `skip` get no offer. `mesh` gives
/// the seam lengths, `normals` and `areas` are per face.
std::vector<Absorption> proposeAbsorptions(const TriMesh& mesh, const MeshTopology& topology,
                                           const std::vector<Vec3>& normals, const std::vector<double>& areas,
                                           const std::vector<Part>& parts, const std::vector<int>& facePart,
                                           const std::vector<uint8_t>& fixed, const std::vector<Absorption>& refused,
                                           const std::vector<int>& skip, const SmallPartOptions& options = {});

/// `labels` with every offered part's faces given the label of the part it joins.
std::vector<int> applyAbsorptions(std::vector<int> labels, const std::vector<Part>& parts,
                                  const std::vector<Absorption>& offers);

}  // namespace parting
