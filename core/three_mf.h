// 3MF files (3D Manufacturing Format, core specification 1.x): a package of
// meshes ("objects") and a build that places them on the printer's plate.
// Slicers (PrusaSlicer, Cura, Bambu Studio) open it with every piece where it
// was put, which a folder of STL files cannot say.
//
// parting writes the package itself (core/zip_writer.h) because lib3mf 1.8
// prints coordinates with six fixed decimals: on a model a few units across
// that collapses small triangles (igea's print piece lost its validity). The
// XML here has nine significant digits, so every float comes back exactly.
// Reading goes through Debian's lib3mf, an independent implementation: the
// checker sees the file as a slicer's library parses it.
#pragma once

#include "core/mesh.h"

#include <string>
#include <vector>

namespace parting {

/// One build item: a mesh and where the build places it (a translation; the
/// pieces parting writes never need a rotation, they are already in their
/// print frame).
struct ThreeMfItem {
  std::string name;               ///< the object's name, shown by slicers
  TriMesh mesh;                   ///< in the object's own coordinates
  Vec3 offset = Vec3::Zero();     ///< the build transform's translation
};

struct ThreeMfModel {
  std::string unit = "millimeter";  ///< 3MF's unit: micron, millimeter, centimeter, inch, foot or meter
  std::vector<ThreeMfItem> items;
  std::vector<std::pair<std::string, std::string>> metadata;  ///< (name, value), e.g. ("Application", "parting")
};

/// Writes `model` to `path`: coordinates and translations as floats, exactly;
/// the same model gives the same bytes. Throws InputError naming the path when
/// it cannot be written or the unit is not one of 3MF's.
void writeThreeMf(const std::string& path, const ThreeMfModel& model);

/// Reads the build of a 3MF file: one item per build item, in build order,
/// with its object's mesh and the translation of its transform. Throws
/// InputError naming the path for a missing or malformed file, a build item
/// that is not a mesh object, or a transform that rotates or scales.
ThreeMfModel readThreeMf(const std::string& path);

}  // namespace parting
