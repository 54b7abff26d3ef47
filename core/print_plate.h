// print.3mf (--process print): every print piece on one build plate, each in
// its print frame (z up, resting on z = 0) and moved sideways so that no two
// overlap, as one 3MF file (core/three_mf.h) a slicer opens ready to slice.
// The print_NN.stl files hold the same pieces one by one.
#pragma once

#include "core/mesh.h"
#include "core/print_piece.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace parting {

struct PlateOptions {
  double gap = 0.0;  ///< space between neighbouring pieces, model units; 0 = 5% of the
                     ///< longest piece side, so pieces never touch whatever the units
};

/// Where each piece goes on the plate.
struct PlateLayout {
  std::vector<Vec3> offsets;  ///< per piece, the translation from its print frame to the plate (z = 0)
  double width = 0.0;         ///< x extent of all placed pieces
  double depth = 0.0;         ///< y extent of all placed pieces
  double gap = 0.0;           ///< the gap used
};

/// Shelf packing: pieces in order of decreasing depth (y extent; ties by
/// index) fill rows left to right, a row ending where it would pass a width
/// about the square root of the total footprint, so the plate comes out
/// roughly square. Each piece's bounding box starts at its slot; boxes are
/// `gap` apart. Pieces keep their z (they already rest on z = 0).
PlateLayout layoutPlate(const std::vector<const TriMesh*>& pieces, const PlateOptions& options = {});

/// The unit print.3mf declares. 3MF requires one; with `--units model` the
/// numbers are written as millimetres, which is what slicers assume for
/// unitless STL as well (result.json and the file's Description say so).
inline constexpr const char* kPlateUnit = "millimeter";

/// The pieces' solids of a print result, in part order, and their layout:
/// the one layout print.3mf, result.json and the CLI summary all use.
std::vector<const TriMesh*> printSolids(const PrintResult& print);
PlateLayout printPlate(const PrintResult& print);

/// "part NN": the object name of piece `id` in print.3mf, matching print_NN.stl.
std::string plateObjectName(int id);

/// Writes the pieces (print frame) as `path` laid out by `layout`. Throws InputError naming the path.
void writePlate(const std::string& path, const std::vector<const TriMesh*>& pieces, const PlateLayout& layout,
                const std::string& units);

/// result.json's "plate" entry of the "print" object.
nlohmann::json plateJson(const std::string& file, const PlateLayout& layout, const std::string& units);

}  // namespace parting
