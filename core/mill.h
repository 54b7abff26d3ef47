// 3-axis milling of the height-field parts (Sec 8.2, `--process mill`). Per
// part, in its mill frame (core/fabrication_frame.h with the origin moved to
// the stock's corner, so the base plane is z = 0 and the part's footprint
// starts at x = y = 0): the stock solid (core/height_field_solid.h), a fine height
// map (core/height_map.h), the ball-end finishing pass (core/gcode.h) and the
// regions the tool cannot reach (core/reachability.h), which the paper does
// not model (Sec 3.4). Lengths are model units throughout; `--units` only
// labels them.
#pragma once

#include "core/fabrication_frame.h"
#include "core/height_map.h"
#include "core/progress.h"
#include "core/reachability.h"
#include "core/solid_check.h"

#include <optional>
#include <vector>

namespace parting {

/// Milling parameters; an unset one takes the default named beside it.
struct MillOptions {
  std::optional<double> toolRadius;     ///< ball-end radius, model units; none = 1% of the input's longest bbox side
  std::optional<double> stepover;       ///< raster line spacing; none = 0.4 x radius (scallop height 2% of r)
  double feed = 1000.0;                 ///< cutting feed, model units per minute (plunges at a third of it)
  std::optional<double> baseThickness;  ///< base plane below the part's lowest point; none = the tool radius,
                                        ///< which keeps the fillet the ball leaves at the wall foot below the part
  std::optional<double> pixelSize;      ///< height-map pixel; none = radius / 5, grown to respect maxPixels
  long maxPixels = 4000000;             ///< cap on a height map's pixel count
  std::optional<double> tolerance;      ///< machining tolerance: G-code moves may run this far below the exact
                                        ///< drop-cutter heights; reach threshold; none = 2% of the radius
};

/// MillOptions with every default filled in for one input.
struct MillSettings {
  double toolRadius = 0.0, stepover = 0.0, feed = 0.0, plungeFeed = 0.0, baseThickness = 0.0;
  double pixelSize = 0.0;   ///< preferred pixel size (a part's map may use a larger one, see maxPixels)
  long maxPixels = 0;
  double tolerance = 0.0;
  double sampleStep = 0.0;  ///< drop-cutter sample spacing along a raster line (radius / 4, at most the pixel)
  double reachSpacing = 0.0;  ///< spacing of the reachability samples on a face (radius / 3)
};

/// Throws InputError("invalid parameter: --tool-radius must be ...") for
/// NaN, infinite, zero or negative lengths and feeds.
void validateMillOptions(const MillOptions& options);

/// The defaults resolved against the input's longest bounding-box side.
MillSettings resolveMillOptions(const MillOptions& options, double longestSide);

/// Everything milled for one part. All geometry is in the mill frame.
struct MilledPart {
  FabricationFrame frame;     ///< mill frame: z = direction, base plane z = 0, footprint from x = y = 0
  TriMesh surface;            ///< the part in the frame
  TriMesh solid;              ///< stock solid: surface, walls, base (coordinates rounded to float, as in STL)
  SolidReport solidCheck;     ///< of `solid`
  Vec3 stockMin = Vec3::Zero(), stockMax = Vec3::Zero();  ///< the solid's bounding box (the stock block)
  HeightMap heightMap;
  double zMin = 0.0, zMax = 0.0;  ///< the part's height range (the height map's value mapping)
  std::vector<Vec3> toolpath; ///< tool-tip positions of the finishing pass
  double safeZ = 0.0;         ///< retract height of the tool tip
  Reachability reach;         ///< per face of `surface` (= of part_NN.obj)
};

struct MillResult {
  MillSettings settings;
  std::vector<MilledPart> parts;  ///< in part id order
};

/// Mills every part: `parts[i]` (input coordinates) along `directions[i]`.
/// Progress stages "mill: ..."; cancellable.
MillResult millParts(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                     const MillSettings& settings, const Progress& progress = {});

/// One part (input coordinates) along `direction`.
MilledPart millPart(const TriMesh& part, const Vec3& direction, const MillSettings& settings,
                    const Progress& progress = {});

}  // namespace parting
