// Labels that the segmentation can leave out without changing its optimum.
//
// Label A is dominated by label B when B can replace A everywhere at no cost:
//  * every face of A is in B (Eq. 6: B allows what A allows),
//  * a face of A that is no-seam under B is no-seam under A, and one that is
//    kFlipped under B is kFlipped under A (Eq. 7 and Sec 5.3's no-deform rule
//    never forbid under B what they allow under A),
//  * B's label cost is no higher (weights), and
//  * the pairwise term does not depend on the labels' directions: seam length
//    (Eq. 7) without the shell constraint. Eq. 4 and Eq. 18 read the
//    directions, so with `--shell` or for printing nothing is dominated.
// Then relabelling every A face as B keeps each seam's cost or removes the
// seam, adds no hard term, and drops A's label cost: no labeling needs A. With
// ~380 sets per face at 600 directions, most small sets from one direction
// lie inside a larger one from a neighbouring direction with the same flags;
// the search then cycles over far fewer labels. The dominated labels stay
// valid labels (a given labeling may use them); they are only not expanded
// and not chosen for a start.
#pragma once

#include "core/mrf_io.h"
#include "core/progress.h"

#include <cstdint>
#include <vector>

namespace parting {

/// Per label: 1 if another label dominates it (see above). Of labels that
/// dominate each other (same faces, same flags, same weight) the lowest index
/// stays. Every dominated label has an undominated dominator, because
/// dominance is transitive. O(entries) plus, per label, subset tests against
/// the labels holding its rarest face, each stopping at the first face that
/// is missing; labels are processed in parallel, the result does not depend
/// on the thread count. Returns all zeros when the problem's pairwise term
/// reads directions (shell, or SeamCost::Planar). Throws Cancelled if
/// progress is cancelled.
std::vector<uint8_t> dominatedLabels(const LabelingModel& model, const Progress& progress = {});

}  // namespace parting
