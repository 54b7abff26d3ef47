// Registration keys between neighbouring mold pieces (issue #5), so the
// pieces go back together in one position only.
//
// Where two pieces' blocks overlapped, the piece carved later (L) lost what
// the earlier one (E) sweeps through on its way out (core/mold.h), so L's
// carved faces lie against E's wall across the carving clearance: these are
// the contact faces. E comes off before L (its path is clear of L). A key
// sits on a contact face: a ball of the key radius centred between the two
// faces is united with E (the bump), and L loses what the ball sweeps through
// when E is pulled along E's direction (the socket: a round groove running
// from the ball out of L, one clearance wider than the ball). So E still
// slides off with its bump, and L, left alone, has only an open groove.
//
// Placement: points sampled on L where E is within three clearances; the
// ball must stay 1.5 radii clear of the cast and lie in the two pieces (six
// probes around it: the side towards L in L, the other in E, and at four
// points of its rim both pieces on either side of the face) and, pulled with
// E, keep clear of the cast; the points
// farthest from the cast first, up to two
// keys per pair, six radii apart. Every key is checked on the result -- both
// solids valid, both cavities still fully molded (cavityCoverage) -- and left
// out when a check fails; moldParts then checks the removal again.
#pragma once

#include "core/mold.h"

#include <utility>
#include <vector>

namespace parting {

struct KeyPlacement {
  int samplesPerPiece = 4000;  ///< candidate points per piece, spread by area
  int perPair = 2;             ///< keys between one pair of pieces at most
  double spacing = 6.0;        ///< least distance between two keys, in key radii
  std::vector<std::pair<int, int>> excludedPairs;  ///< (bump, socket) pairs that get no key
};

/// Adds keys of `radius` to the carved `pieces` (input coordinates; carveRank
/// and clearance set); `parts` are their cavities (the cast), `coverageTolerance`
/// as for cavityCoverage. Returns the keys made; `leftOut` counts the placed
/// keys whose checks failed. Progress stage "mold: keys"; cancellable.
std::vector<MoldKey> addRegistrationKeys(std::vector<MoldPiece>& pieces, const std::vector<TriMesh>& parts,
                                        double radius, double coverageTolerance, int* leftOut,
                                        const KeyPlacement& placement = {}, const Progress& progress = {});

}  // namespace parting
