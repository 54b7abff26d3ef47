#include "core/mill.h"

#include "core/drop_cutter.h"
#include "core/errors.h"
#include "core/gcode.h"
#include "core/mesh_io.h"
#include "core/height_field_solid.h"

#include <algorithm>
#include <cmath>

namespace parting {

namespace {

void requireLength(const std::optional<double>& v, const char* what) {
  if (v && !(std::isfinite(*v) && *v > 0.0 && *v < 1e12))
    throw InputError(std::string("invalid parameter: ") + what + " must be a positive length (model units)");
}


}  // namespace

void validateMillOptions(const MillOptions& o) {
  requireLength(o.toolRadius, "--tool-radius");
  requireLength(o.stepover, "--stepover");
  requireLength(o.pixelSize, "pixel size");
  if (o.baseThickness && !(std::isfinite(*o.baseThickness) && *o.baseThickness >= 0.0 && *o.baseThickness < 1e12))
    throw InputError("invalid parameter: base thickness must be >= 0 (model units)");
  requireLength(o.tolerance, "mill tolerance");
  if (!(std::isfinite(o.feed) && o.feed > 0.0 && o.feed < 1e9))
    throw InputError("invalid parameter: --feed must be a positive speed (units per minute)");
  if (o.maxPixels < 1024 || o.maxPixels > 400000000L)
    throw InputError("invalid parameter: height-map pixel cap must be in [1024, 4e8]");
  if (o.toolRadius && o.stepover && *o.stepover > 2.0 * *o.toolRadius)
    throw InputError("invalid parameter: --stepover must not exceed the tool diameter (2 x --tool-radius)");
}

MillSettings resolveMillOptions(const MillOptions& o, double longestSide) {
  MillSettings s;
  const double size = longestSide > 0.0 ? longestSide : 1.0;
  s.toolRadius = o.toolRadius.value_or(0.01 * size);
  s.stepover = o.stepover.value_or(0.4 * s.toolRadius);
  s.feed = o.feed;
  s.plungeFeed = o.feed / 3.0;
  s.baseThickness = o.baseThickness.value_or(s.toolRadius);
  s.pixelSize = o.pixelSize.value_or(s.toolRadius / 5.0);
  s.maxPixels = o.maxPixels;
  s.tolerance = o.tolerance.value_or(0.02 * s.toolRadius);
  s.sampleStep = std::min(s.toolRadius / 4.0, s.pixelSize);
  s.reachSpacing = s.toolRadius / 3.0;
  return s;
}

MilledPart millPart(const TriMesh& part, const Vec3& direction, const MillSettings& s, const Progress& progress) {
  MilledPart m;
  // The part frame, its origin lowered by the base thickness: z = 0 is the base.
  m.frame = fabricationFrame(part, direction);
  m.frame.origin -= s.baseThickness * m.frame.z;
  m.surface = toFrame(part, m.frame);
  const Vec3 extent = m.frame.extent;
  m.zMin = s.baseThickness, m.zMax = s.baseThickness + extent.z();

  m.solid = roundedToFloat(millStock(m.surface, 0.0));
  m.solidCheck = checkSolid(m.solid);
  m.stockMin = Vec3::Zero();
  m.stockMax = Vec3(extent.x(), extent.y(), m.zMax);
  progress.checkCancel();

  const double px = heightMapPixelSize(extent.head<2>(), s.pixelSize, s.maxPixels);
  const int w = std::max(1, static_cast<int>(std::ceil(extent.x() / px)));
  const int h = std::max(1, static_cast<int>(std::ceil(extent.y() / px)));
  m.heightMap = rasterizeHeightMap(m.surface, Vec2::Zero(), px, w, h);
  progress.checkCancel();

  const DropCutter cutter(m.surface, s.toolRadius);
  ToolpathOptions t;
  t.stepover = s.stepover;
  t.sampleStep = s.sampleStep;
  t.tolerance = s.tolerance;
  t.floorZ = 0.0;
  // Grown by the radius plus a little, so each line starts and ends with the ball clear of the part.
  t.min = -Vec2::Constant(1.05 * s.toolRadius);
  t.max = extent.head<2>() + Vec2::Constant(1.05 * s.toolRadius);
  m.toolpath = rasterToolpath(cutter, t, progress);
  m.safeZ = m.zMax + std::max(2.0 * s.toolRadius, 0.05 * extent.z());

  ReachabilityOptions ro;
  ro.tolerance = s.tolerance;
  ro.sampleSpacing = s.reachSpacing;
  m.reach = analyzeReachability(m.surface, cutter, ro, progress);
  return m;
}

MillResult millParts(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                     const MillSettings& settings, const Progress& progress) {
  MillResult r;
  r.settings = settings;
  for (size_t i = 0; i < parts.size(); ++i) {
    progress.report("mill", static_cast<double>(i) / std::max<size_t>(1, parts.size()));
    r.parts.push_back(millPart(parts[i], directions[i], settings, progress));
  }
  progress.report("mill", 1.0);
  return r;
}

}  // namespace parting
