// The repair of candidate sets (after Sec 4.1 and 6.4): when a part cannot be
// made a height field (its remeshing fails) or only far from its input, the
// gamma-relaxation gave its label a fold that the deformation cannot undo.
// The repair takes the part's flipped faces out of the sets that would absorb
// the same fold, and relabels the faces that lost their label's entry, so the
// search can continue from the current labeling (core/pipeline.cpp runs the
// rounds).
#pragma once

#include "core/face_sets.h"
#include "core/mesh_topology.h"
#include "core/parts.h"

#include <cstdint>
#include <vector>

namespace parting {

/// Takes the faces flagged kFlipped in the own set of each part in `badParts`
/// (parts[p].label) and lying in that part out of every set that flags them
/// flipped too and whose direction is within 60 degrees of the part's:
/// neighbouring directions absorb the same fold. A face that an earlier round already took (`takenBefore`, one entry
/// per face, grown and updated here) leaves every set that flags it flipped,
/// whatever its direction: the fold moved to a label farther away and failed
/// there too. A face always keeps its last entry; occlusion flags stay as they
/// are (fewer faces occlude less, so they remain conservative, Eq. 7); each
/// changed set's area is recomputed from `areas` (per face). Returns the number
/// of entries taken out.
int64_t removeFlippedEntries(std::vector<CandidateSet>& sets, const std::vector<Part>& parts,
                             const std::vector<int>& facePart, const std::vector<int>& badParts,
                             const std::vector<double>& areas, std::vector<char>& takenBefore);

/// Labels for `sets` close to `labels`: a face whose label's set no longer
/// contains it takes a neighbour's label whose set contains it, seam-free
/// there (no flag) if possible, else the first set that contains it without
/// a flag, else any. Every face must still be in some set.
std::vector<int> relabelRemoved(const MeshTopology& topo, const std::vector<CandidateSet>& sets,
                                std::vector<int> labels);

}  // namespace parting
