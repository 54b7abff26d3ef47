// Feasibility of painted constraints (Sec 5.3: "We therefore check if the
// constraints are feasible and give a warning to the user if this is not the
// case"). Necessary conditions, checked against the candidate sets:
//  * a no-deformation face needs a set where it satisfies (C1) (not kFlipped);
//  * a connected no-seam region and its neighbours must all share one label
//    (no edge of a no-seam face may be a seam), so one set must contain them
//    all, with the region's no-deformation faces unflipped in it.
#pragma once

#include "core/constraints.h"
#include "core/face_sets.h"
#include "core/mesh_topology.h"

#include <string>
#include <vector>

namespace parting {

struct ConstraintIssue {
  std::string message;     ///< one line naming the problem and a face
  std::vector<int> faces;  ///< the offending faces (to frame them)
};

/// Empty when every painted region can be satisfied by some label.
std::vector<ConstraintIssue> checkConstraintFeasibility(const MeshTopology& topology,
                                                        const std::vector<CandidateSet>& sets,
                                                        const UserConstraints& constraints);

}  // namespace parting
