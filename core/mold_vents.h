// Where air is trapped when a mold is filled (issue #5: "pour spout and
// vents at the highest point along a chosen pouring direction"). The liquid
// rises along the pouring direction `up`; air escapes upwards along the
// cavity wall (the cast's surface) unless it sits in a pocket: a local
// maximum of the surface from which every path to higher ground first drops
// by more than `depth`. The spout vents the highest point; every other
// pocket needs a vent, a thin hole from its top out through the mold piece.
//
// Found on the cast's surface (the parts welded at their shared seam
// vertices): strict local maxima of the height along `up`, each flooded
// over the vertices no more than `depth` below it; a flood that reaches a
// higher vertex (or a higher maximum's flood, which leads up to it) lets
// the air out, one that does not is a pocket. Each vertex joins one flood
// at most (maxima from the highest down), so the search costs O(V log V).
#pragma once

#include "core/mesh.h"

#include <vector>

namespace parting {

struct AirPocket {
  Vec3 at = Vec3::Zero();  ///< the pocket's top, input coordinates
  std::vector<int> parts;  ///< the parts (cast faces) meeting there
};

/// The pockets of the cast made of `parts`, highest first, the highest point
/// of all included (the spout's place when there is one).
std::vector<AirPocket> airPockets(const std::vector<TriMesh>& parts, const Vec3& up, double depth);

}  // namespace parting
