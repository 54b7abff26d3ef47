// `parting check` on the outputs of --process mill (core/mill_output.h),
// from the files alone: each part's stock solid is a valid solid
// (core/solid_check.h), and its G-code, parsed and sampled densely along
// every move, never puts the ball into the part surface (part_NN.obj mapped
// into the mill frame by the frame in result.json) by more than the
// tolerance, never below the base plane, and never with its centre under the
// surface.
#pragma once

#include "core/check.h"
#include "core/gcode.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace parting {

/// Deepest intrusion of a ball of `radius` into `surface` (both in the same
/// frame, z up) along `moves`, sampled every `spacing`: max over samples of
/// radius - distance(centre, surface), or of the centre's depth below the
/// surface when it is under it (+ radius). Negative = clear everywhere.
/// `lowestTip` receives the lowest tip height met.
double maxBallPenetration(const std::vector<GcodeMove>& moves, const TriMesh& surface, double radius, double spacing,
                          double* lowestTip = nullptr);

/// The items "solid" and "gcode" for one part: `entry` is result.json's
/// parts[i] (with its "mill" object), `summary` result.json's "mill", `part`
/// the part file as read (input coordinates), `dir` the output directory.
std::vector<CheckItem> checkMillPart(const nlohmann::json& entry, const nlohmann::json& summary, const TriMesh& part,
                                     const std::string& dir);

}  // namespace parting
