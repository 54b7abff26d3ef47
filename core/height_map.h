// A part as a raster height field: for each pixel centre of a grid in the
// part's fabrication frame (core/fabrication_frame.h), the height of the
// surface along the direction. A part is a height field exactly (C1, C2,
// Sec 3), so each pixel centre is covered by at most one face (shared edges
// aside), and the raster is its "depth image" as a CNC or CAM tool takes it.
// Written as a 16-bit greyscale PNG with a JSON sidecar (format below).
#pragma once

#include "core/mesh.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace parting {

struct HeightMap {
  int width = 0, height = 0;    ///< pixels along frame x and frame y
  double pixelSize = 0.0;       ///< side of a square pixel, model units
  Vec2 origin = Vec2::Zero();   ///< frame (x, y) of the corner of pixel (0, 0) (its minimum x and y)
  std::vector<double> z;        ///< #width*height, row-major, row 0 at the *smallest* y; NaN = no surface

  double& at(int col, int row) { return z[static_cast<size_t>(row) * width + col]; }
  double at(int col, int row) const { return z[static_cast<size_t>(row) * width + col]; }
  /// Frame (x, y) of a pixel's centre.
  Vec2 centre(int col, int row) const { return origin + pixelSize * Vec2(col + 0.5, row + 0.5); }
};

/// Pixel size, model units, for a part whose footprint is `size` (frame x, y):
/// `preferred`, grown when needed so the grid has at most `maxPixels` pixels.
double heightMapPixelSize(const Vec2& size, double preferred, long maxPixels);

/// Rasterizes `surface` (frame coordinates, z up) on the grid of `width` x
/// `height` pixels of side `pixelSize` starting at `origin`: each pixel centre
/// takes the height of the face above it (the highest where several meet, on
/// shared edges), NaN where there is none. Faces with no projected area are
/// skipped (their edges belong to their neighbours).
HeightMap rasterizeHeightMap(const TriMesh& surface, const Vec2& origin, double pixelSize, int width, int height);

/// The 16-bit encoding: 0 = no surface; v in 1..65535 is the height
/// zMin + (v - 1) * (zMax - zMin) / 65534. Rows are written top row first, so
/// the PNG's first row is the grid's *largest* y (the picture is a view from
/// +Z with +Y up). Heights are clamped to [zMin, zMax].
std::vector<uint16_t> encodeHeightMap(const HeightMap& map, double zMin, double zMax);

/// The sidecar JSON (format "parting-heightmap", version 1): image file,
/// width, height, pixel size, origin, z range, the value mapping, the frame
/// axes and origin in input coordinates, units.
nlohmann::json heightMapJson(const HeightMap& map, double zMin, double zMax, const std::string& image,
                             const nlohmann::json& frame, const std::string& units);

}  // namespace parting
