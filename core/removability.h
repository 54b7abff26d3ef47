// Can the mold pieces be taken off the cast, one after another, each by a
// straight pull along its own fabrication direction? The paper leaves this to
// the user (Sec 3.4, 9.1, Fig. 13-14): (C1)-(C3) make each piece's cavity a
// height field and its seams interlock-free, but a piece's sweep may still
// run into another piece or into the cast itself (a face that is not
// ray-accessible along its direction).
//
// The test is on the solids. Piece i, pulled along d_i, sweeps the volume of
// every point of it moved by t d_i, t > 0; it collides with piece j exactly
// when a ray from some point of piece i's boundary along d_i meets piece j's
// boundary. So points are sampled on each piece's faces (area-weighted, a
// fixed count per piece) and a ray is cast from each; a hit on piece j means
// "j blocks i", and an odd number of hits means the point already lies inside
// j (when 1% of the samples do, the two pieces overlap). A hit on the cast's surface outside piece i's
// own cavity means the cast blocks i for ever. Pieces then come off greedily:
// any piece none of whose blockers is still in place; since taking a piece
// away never blocks another, the greedy order finds one whenever one exists.
#pragma once

#include "core/mesh.h"
#include "core/progress.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace parting {

struct RemovabilityOptions {
  int samplesPerPiece = 6000;   ///< ray origins per piece, spread over its faces by area
  double offset = 2e-6;         ///< rays start this far along d (fraction of the scene's bbox diagonal), so a
                                ///< piece's own surface and surfaces touching it at the origin are not hit;
                                ///< less than the clearance of carved pieces (core/mold.h, kSweepLift), so no
                                ///< ray starts inside the neighbour across that gap
};

/// One thing in the way of a piece.
struct Blocking {
  int piece = -1;      ///< the piece that cannot be pulled
  int by = -1;         ///< the piece in its way, or -1 for the cast
  bool overlap = false;///< at least 1% of the samples of `piece` lie inside `by`: the two solids intersect
  int samples = 0;     ///< samples of `piece` whose ray met `by`
  int inside = 0;      ///< samples of `piece` whose ray met `by` an odd number of times (lie inside it)
  Vec3 where = Vec3::Zero();  ///< one such sample (input coordinates)
};

struct RemovabilityResult {
  bool removable = false;       ///< every piece comes off in `order`
  std::vector<int> order;       ///< pieces in the order they come off (all of them when removable)
  std::vector<int> stuck;       ///< pieces still in place when no further one can come off
  std::vector<Blocking> blocking;  ///< every (piece, by) pair found, by piece then by
  int samplesPerPiece = 0;

  /// One line per stuck piece: "piece 3 is blocked by piece 5 (12 samples, at (x, y, z))".
  std::vector<std::string> explain() const;
  nlohmann::json toJson() const;
};

/// `pieces[i]` (closed solids, input coordinates) pulled along `directions[i]`
/// (unit); `cast` is the cast's surface with `castOwner[f]` the piece whose
/// cavity face f is (rays of piece i ignore cast faces owned by i).
RemovabilityResult analyzeRemovability(const std::vector<TriMesh>& pieces, const std::vector<Vec3>& directions,
                                       const TriMesh& cast, const std::vector<int>& castOwner,
                                       const RemovabilityOptions& options = {}, const Progress& progress = {});

/// The removal order and stuck pieces implied by `blocking` among `count`
/// pieces (the greedy step of analyzeRemovability; fills order/stuck/removable).
void orderRemoval(int count, RemovabilityResult& result);

}  // namespace parting
