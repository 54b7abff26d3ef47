#include "core/print_plate.h"

#include "core/three_mf.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace parting {

PlateLayout layoutPlate(const std::vector<const TriMesh*>& pieces, const PlateOptions& options) {
  const int n = static_cast<int>(pieces.size());
  PlateLayout layout;
  layout.offsets.assign(n, Vec3::Zero());
  std::vector<std::array<Vec3, 2>> boxes(n);
  double longest = 0.0;
  for (int i = 0; i < n; ++i) {
    boxes[i] = boundingBox(*pieces[i]);
    longest = std::max(longest, (boxes[i][1] - boxes[i][0]).head<2>().maxCoeff());
  }
  layout.gap = options.gap > 0.0 ? options.gap : 0.05 * longest;
  if (n == 0) return layout;
  const double gap = layout.gap;
  auto width = [&](int i) { return boxes[i][1].x() - boxes[i][0].x(); };
  auto depth = [&](int i) { return boxes[i][1].y() - boxes[i][0].y(); };

  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return depth(a) > depth(b); });
  double footprint = 0.0, widest = 0.0;
  for (int i = 0; i < n; ++i) {
    footprint += (width(i) + gap) * (depth(i) + gap);
    widest = std::max(widest, width(i));
  }
  const double rowLimit = std::max(widest, std::sqrt(footprint));

  double x = 0.0, y = 0.0, rowDepth = 0.0;
  for (int i : order) {
    if (x > 0.0 && x + width(i) > rowLimit) {  // next row
      y += rowDepth + gap;
      x = 0.0;
      rowDepth = 0.0;
    }
    layout.offsets[i] = Vec3(x - boxes[i][0].x(), y - boxes[i][0].y(), 0.0);
    layout.width = std::max(layout.width, x + width(i));
    x += width(i) + gap;
    rowDepth = std::max(rowDepth, depth(i));
  }
  layout.depth = y + rowDepth;
  return layout;
}

std::vector<const TriMesh*> printSolids(const PrintResult& print) {
  std::vector<const TriMesh*> out;
  for (const PrintPiece& p : print.pieces) out.push_back(&p.solid);
  return out;
}

PlateLayout printPlate(const PrintResult& print) { return layoutPlate(printSolids(print)); }

std::string plateObjectName(int id) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "part %02d", id);
  return buf;
}

void writePlate(const std::string& path, const std::vector<const TriMesh*>& pieces, const PlateLayout& layout,
                const std::string& units) {
  ThreeMfModel model;
  model.unit = kPlateUnit;
  model.metadata = {{"Application", "parting"},
                    {"Description", units == "mm" ? "support-free print pieces (Sec 8.5), millimetres"
                                                  : "support-free print pieces (Sec 8.5), model units written as millimetres"}};
  for (size_t i = 0; i < pieces.size(); ++i)
    model.items.push_back({plateObjectName(static_cast<int>(i)), *pieces[i], layout.offsets[i]});
  writeThreeMf(path, model);
}

nlohmann::json plateJson(const std::string& file, const PlateLayout& layout, const std::string& units) {
  nlohmann::json j = {{"file", file},
                      {"unit", kPlateUnit},
                      {"units", units},
                      {"pieces", layout.offsets.size()},
                      {"width", layout.width},
                      {"depth", layout.depth},
                      {"gap", layout.gap},
                      {"coordinates", "each piece as in print_NN.stl, moved by a build-item translation so that none overlap"}};
  if (units != "mm") j["note"] = "3MF requires a unit: model units are written as millimetres, unscaled";
  return j;
}

}  // namespace parting
