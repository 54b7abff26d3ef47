// The files of `--process mold` in an output directory, and their entries in
// result.json. Per part NN (the part ids of part_NN.obj):
//   mold_NN.stl, mold_NN.obj   the mold piece in INPUT coordinates (assembled
//                              around the cast; STL float32, OBJ the same
//                              coordinates), checked as a solid
// and, in result.json's "mold" object, the removal analysis
// (core/removability.h): removable or not, the order, the blocking pairs.
#pragma once

#include "core/mold.h"

#include <nlohmann/json.hpp>

#include <string>

namespace parting {

/// Writes the mold files of `mold` into `dir` (which exists). Returns, per
/// part, the object result.json lists under parts[i]["mold"], and fills
/// `summary` with the "mold" object of result.json (settings, removability).
/// Throws InputError when a file cannot be written.
std::vector<nlohmann::json> writeMoldFiles(const std::string& dir, const MoldResult& mold, const std::string& units,
                                           nlohmann::json* summary);

/// "mold_NN.stl" or "mold_NN.obj" (`kind` "stl" or "obj").
std::string moldFileName(int id, const std::string& kind);

}  // namespace parting
