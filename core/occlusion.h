// Occlusion marking in candidate sets (Sec 5, Eq. 7): a face of L_j that
// overlaps another face of L_j in the projection along d(L_j) may not carry a
// seam edge under label j. Overlap is the exact positive-area test of
// core/overlap.h in the frame of core/projection.h.
//
// Most sets are decided from their boundary alone. For an oriented patch
// projected to the plane, at a generic point p, #front(p) - #back(p) = s(p),
// the winding number of the projected boundary around p. If the projected
// boundary is simple (C2) and has at most one counter-clockwise loop, then
// s(p) <= 1, so two faces covering p imply a back face covering p: only front
// faces against back faces (and back against back) need testing, and a set
// without back faces has no overlap at all (Lipman's result cited in Sec 3).
// Otherwise s is constant on each region of faces the projected boundary does
// not enter: regions with s >= 2 are occluded throughout, and exact tests
// remain only for pairs with a back face or a face the boundary enters.
// Either way a face needs one overlapping partner, so each search stops at
// its first hit.
#pragma once

#include "core/face_sets.h"
#include "core/mesh.h"
#include "core/mesh_topology.h"
#include "core/progress.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace parting {

struct OcclusionOptions {
  /// Mark both faces of an overlapping pair (see the notes: with only the lower
  /// one marked, a seam may cut the upper layer of a fold). false = the paper's
  /// rule: only the face that is lower along d where the two overlap.
  bool markBoth = true;
  /// Decide sets from their boundary where the winding argument allows (above).
  /// false = always run the full pairwise test (reference; same result, slower).
  bool shortcut = true;
};

struct OcclusionStats {
  int64_t setsScanned = 0;      ///< sets processed
  int64_t setsShortcut = 0;     ///< sets decided by the boundary shortcut (no full pairwise test)
  int64_t pairsTested = 0;      ///< exact triangle-pair and segment-pair tests run
  int64_t occludedEntries = 0;  ///< entries that carry kOccluded afterwards
};

/// Sets kOccluded on every entry of every set whose face overlaps another face
/// of the same set in the projection along the set's direction (and clears it
/// elsewhere). `mesh` is the unit-cube mesh the sets were built on. Sets are
/// processed in parallel; the result does not depend on the thread count.
/// Throws InputError for a set whose face ids or flags are inconsistent, and
/// Cancelled if progress.cancel is raised.
void markOccludedFaces(const TriMesh& mesh, const MeshTopology& topo, std::vector<CandidateSet>& sets,
                       const OcclusionOptions& options = {}, const Progress& progress = {},
                       OcclusionStats* stats = nullptr);

/// All pairs (f, g), f < g, of faces in `faces` (global face ids) whose
/// projections along d overlap with positive area. Sorted. For the checker and
/// as the reference the shortcut is compared against.
std::vector<std::pair<int, int>> overlappingFacePairs(const TriMesh& mesh, const std::vector<int>& faces,
                                                      const Vec3& d);

}  // namespace parting
