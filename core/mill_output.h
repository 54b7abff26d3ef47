// The files of `--process mill` in an output directory, and their entries in
// result.json. Per part NN (the part ids of part_NN.obj):
//   mill_NN.stl, mill_NN.obj   the stock solid in the mill frame (STL float32;
//                              OBJ the same coordinates), checked as a solid
//   heightmap_NN.png/.json     16-bit height map and its sidecar (core/height_map.h)
//   mill_NN.gcode              the ball-end finishing pass (core/gcode.h)
// and unreachable.json: per part, per face of part_NN.obj, the lift the
// tangent ball needs (core/reachability.h), for the editor's heat map.
#pragma once

#include "core/mill.h"

#include <nlohmann/json.hpp>

#include <string>

namespace parting {

/// Writes the mill files of `mill` into `dir` (which exists). Returns, per
/// part, the object result.json lists under parts[i]["mill"], and fills
/// `summary` with the "mill" object of result.json (settings and totals).
/// Throws InputError when a file cannot be written.
std::vector<nlohmann::json> writeMillFiles(const std::string& dir, const MillResult& mill, const std::string& units,
                                           nlohmann::json* summary);

/// The mill file names of part `id`: "mill_NN.stl" etc. `kind` is one of
/// "stl", "obj", "gcode", "png", "json".
std::string millFileName(int id, const std::string& kind);

/// Per face of part_NN.obj, the unreachable depth read back from
/// unreachable.json in `dir`; one vector per part (empty when absent).
/// Throws InputError on a malformed file.
std::vector<std::vector<double>> readUnreachableDepths(const std::string& dir);

}  // namespace parting
