// The files of `--process print` in an output directory, and their entries in
// result.json. Per part NN (the part ids of part_NN.obj):
//   print_NN.stl, print_NN.obj   the closed part in its print frame (z up,
//                                resting on z = 0; STL float32, OBJ the same
//                                coordinates), checked as a solid
// and print.3mf, every piece on one build plate (core/print_plate.h).
// result.json lists, per part, the frame (to_input places the piece back in
// the input), the support it would still need and its caps; and in "print"
// the settings and totals.
#pragma once

#include "core/print_piece.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace parting {

/// Writes the print files of `print` into `dir` (which exists). Returns, per
/// part, the object result.json lists under parts[i]["print"], and fills
/// `summary` with the "print" object of result.json.
/// Throws InputError when a file cannot be written.
std::vector<nlohmann::json> writePrintFiles(const std::string& dir, const PrintResult& print, const std::string& units,
                                            nlohmann::json* summary);

/// The plate file's name in the output directory.
inline constexpr const char* kPlateFile = "print.3mf";

/// "print_NN.stl" or "print_NN.obj" for part `id`.
std::string printFileName(int id, const std::string& kind);

}  // namespace parting
