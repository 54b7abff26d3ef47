// Reference alpha-expansion for the benchmark and for tests: the plain method
// of Boykov et al. 2001 with Delong et al.'s label costs, as gco-v3 runs it
// (Sec 7: the paper used a modified gco). Full cycles over all labels in a
// random order, a max-flow graph over the whole mesh rebuilt for every
// expansion, no skipping, a from-scratch energy after every move. Same energy
// as core/alpha_expansion.h (Eq. 5-8), written independently of it so that
// each checks the other.
#pragma once

#include "core/alpha_expansion.h"

#include <cstdint>
#include <vector>

namespace parting::bench {

/// Runs to convergence (a full cycle without improvement, at most 50 cycles)
/// from a coherent initial labeling (each face takes the first label in a
/// random order, from `seed`, that contains it and is allowed for it). Writes
/// the labels to *labels if given and returns their energy. Throws InputError
/// if a face has no allowed label.
Energy referenceAlphaExpansion(const SegmentationProblem& problem, uint64_t seed, std::vector<int>* labels);

/// The same from the initial labeling of a given label order (a permutation of
/// the sets), cycling in that order: with AlphaExpansionSolver::labelOrder()
/// after initializeRandom(), both solvers start from the same state and, as
/// every skipped expansion would have failed, should reach the same energy
/// (up to ties between equally good cuts). Throws InputError for a bad order.
Energy referenceAlphaExpansion(const SegmentationProblem& problem, const std::vector<int>& order,
                               std::vector<int>* labels);

/// The same from a given initial labeling (each face in its label's set),
/// cycling over every label in `order`: AlphaExpansionSolver's start after
/// initializeRandom() leaves out dominated labels (core/label_dominance.h),
/// which the reference still expands, so it solves the whole problem.
Energy referenceAlphaExpansion(const SegmentationProblem& problem, const std::vector<int>& order,
                               const std::vector<int>& start, std::vector<int>* labels);

}  // namespace parting::bench
