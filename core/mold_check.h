// `parting check` on the outputs of --process mold (core/mold_output.h), from
// the files alone: each mold piece is a valid solid (core/solid_check.h), and
// the removal analysis (core/removability.h) run again on the written pieces,
// the part files (the cast) and the directions of result.json gives the
// verdict result.json states, and every piece still molds its part (cavity
// coverage, core/mold.h) exactly when result.json says the mold is complete,
// and every registration key and vent result.json lists is in the files. A mold that does not come apart passes when
// result.json says so: the check verifies that the user is told the truth;
// `parting segment --require-removable` is what insists on removability.
#pragma once

#include "core/check.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace parting {

/// The "solid" item of one part's piece; `entry` is result.json's parts[i].
CheckItem checkMoldPiece(const nlohmann::json& entry, const std::string& dir);

/// The pieces result.json's parts[i].mold.solid name, read from `dir`;
/// returns an empty string, or why they could not be read.
std::string readMoldPieces(const nlohmann::json& result, const std::string& dir, std::vector<TriMesh>* pieces);

/// The global "removal" item. `result` is result.json, `parts` the part files
/// as read, `pieces` the mold pieces (readMoldPieces), `directions` the parts' directions.
CheckItem checkMoldRemoval(const nlohmann::json& result, const std::vector<TriMesh>& parts,
                           const std::vector<TriMesh>& pieces, const std::vector<Vec3>& directions,
                           const Progress& progress = {});

/// The global "keys" item: every key result.json lists is in the files -- the
/// point half a radius from its centre towards the socket piece lies inside
/// the bump piece (its ball) and outside the socket piece (its groove).
CheckItem checkMoldKeys(const nlohmann::json& result, const std::vector<TriMesh>& pieces);

/// The global "vents" item: above every vent's air pocket that result.json
/// lists (half a wall along the piece's direction) no piece has material.
CheckItem checkMoldVents(const nlohmann::json& result, const std::vector<TriMesh>& pieces);

}  // namespace parting
