// Reference occlusion marking for the benchmark: the paper's method (Sec 7) —
// per set, project every face, find candidate pairs with CGAL's
// box_intersection_d (Zomorodian & Edelsbrunner) and run the exact 2D triangle
// test on each pair. No shortcuts; used to measure core/occlusion and to check
// that both mark exactly the same faces.
#pragma once

#include "core/face_sets.h"

#include <cstdint>
#include <vector>

namespace parting::bench {

/// Per set, per entry: true where the face overlaps another face of the set
/// (both faces of a pair are marked, as in core/occlusion).
std::vector<std::vector<uint8_t>> referenceOccludedEntries(const TriMesh& mesh, const std::vector<CandidateSet>& sets,
                                                           int64_t* pairsTested = nullptr);

}  // namespace parting::bench
