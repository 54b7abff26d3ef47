// The finishing pass of a milled part (Sec 8.2) as G-code: a raster (zigzag)
// of lines along the frame's x axis, `stepover` apart in y, over the part's
// footprint grown by the tool radius, the tool tip at the drop-cutter height
// (core/drop_cutter.h) of every point -- never below the surface -- or at
// the floor (the stock's base plane) where the ball misses the part. The
// straight moves between sampled points are refined where the exact height
// between them rises above the move, and merged where they stay close to it;
// then every move is checked as `parting check` checks it (the ball's
// intrusion into the surface, DropCutter::intrusion, at the checker's points
// along the move and between them) and split, its middle raised to the exact
// height, until the ball stays within tolerance / 2 of the surface.
#pragma once

#include "core/drop_cutter.h"
#include "core/progress.h"

#include <string>
#include <vector>

namespace parting {

/// `parting check` (core/mill_check.h) samples every G-code move every
/// kGougeCheckSpacing x the tool radius; the toolpath is verified at those
/// points and the ones between them.
constexpr double kGougeCheckSpacing = 1.0 / 16.0;

struct ToolpathOptions {
  double stepover = 0.0;     ///< distance between raster lines (> 0), model units
  double sampleStep = 0.0;   ///< spacing of the drop-cutter samples along a line (> 0), model units
  double tolerance = 0.0;    ///< how deep the ball may go into the surface, as `parting check` measures it (> 0)
  double floorZ = 0.0;       ///< lowest tip height (the stock's base plane)
  Vec2 min = Vec2::Zero();   ///< raster region in the frame: the footprint's box grown by the radius
  Vec2 max = Vec2::Zero();
};

/// Tool-tip positions (frame coordinates) of the zigzag finishing pass, one
/// polyline over all lines. Progress stage "mill: toolpath"; cancellable.
std::vector<Vec3> rasterToolpath(const DropCutter& cutter, const ToolpathOptions& options,
                                 const Progress& progress = {});

struct GcodeHeader {
  std::string title;          ///< first comment line (part, file)
  std::string units = "model";///< "mm" emits G21; "model" emits no unit command and says so
  double toolRadius = 0.0;
  double stepover = 0.0;
  double feed = 0.0;          ///< cutting feed, units per minute
  double plungeFeed = 0.0;    ///< feed of the first descent, units per minute
  double safeZ = 0.0;         ///< retract height (tool tip), above the stock
  Vec3 stockMin = Vec3::Zero(), stockMax = Vec3::Zero();
};

/// G-code text: header comments (units, tool, stepover, feed, frame, stock),
/// G90/G17/G21 set-up, a rapid to the safe height and above the first point,
/// a plunge, G1 moves through `path`, and a retract. Coordinates are the tool
/// tip in the part's mill frame, printed with 6 decimals.
std::string writeGcode(const std::vector<Vec3>& path, const GcodeHeader& header);

/// One linear move read back from G-code.
struct GcodeMove {
  Vec3 from, to;
  bool rapid = false;  ///< G0
};

/// Parses the G0/G1 moves of G-code (absolute XYZ, modal G0/G1, comments in
/// ';' and '(...)'; other words ignored). The first move starts at `start`.
/// Throws InputError naming `source` and the line on a malformed number or
/// an unsupported mode (G91 relative, arcs G2/G3).
std::vector<GcodeMove> parseGcodeMoves(const std::string& text, const std::string& source,
                                       const Vec3& start = Vec3::Zero());

}  // namespace parting
