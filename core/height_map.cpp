#include "core/height_map.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace parting {

double heightMapPixelSize(const Vec2& size, double preferred, long maxPixels) {
  const double area = std::max(size.x(), preferred) * std::max(size.y(), preferred);
  const double smallest = std::sqrt(area / static_cast<double>(std::max(1L, maxPixels)));
  return std::max(preferred, smallest * 1.0001);
}

HeightMap rasterizeHeightMap(const TriMesh& s, const Vec2& origin, double px, int width, int height) {
  HeightMap map;
  map.width = width, map.height = height, map.pixelSize = px, map.origin = origin;
  map.z.assign(static_cast<size_t>(width) * height, std::numeric_limits<double>::quiet_NaN());
  // Rows in parallel; each row scans the faces whose y range meets it. Faces
  // are bucketed by their first row so that a row looks at few of them.
  std::vector<std::vector<int>> rowFaces(height);
  for (int f = 0; f < s.numFaces(); ++f) {
    double y0 = 1e300, y1 = -1e300;
    for (int k = 0; k < 3; ++k) y0 = std::min(y0, s.V[s.F[f][k]].y()), y1 = std::max(y1, s.V[s.F[f][k]].y());
    const int r0 = std::max(0, static_cast<int>(std::ceil((y0 - origin.y()) / px - 0.5)));
    const int r1 = std::min(height - 1, static_cast<int>(std::floor((y1 - origin.y()) / px - 0.5)));
    for (int r = r0; r <= r1; ++r) rowFaces[r].push_back(f);
  }
  tbb::parallel_for(0, height, [&](int row) {
    const double y = origin.y() + (row + 0.5) * px;
    for (const int f : rowFaces[row]) {
      const Vec3 &a = s.V[s.F[f][0]], &b = s.V[s.F[f][1]], &c = s.V[s.F[f][2]];
      const double det = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
      if (!(std::abs(det) > 0.0)) continue;
      const double x0 = std::min({a.x(), b.x(), c.x()}), x1 = std::max({a.x(), b.x(), c.x()});
      const int c0 = std::max(0, static_cast<int>(std::ceil((x0 - origin.x()) / px - 0.5)));
      const int c1 = std::min(width - 1, static_cast<int>(std::floor((x1 - origin.x()) / px - 0.5)));
      for (int col = c0; col <= c1; ++col) {
        const double x = origin.x() + (col + 0.5) * px;
        // Barycentric coordinates of the pixel centre; a small slack keeps
        // centres on shared edges from falling between two faces.
        const double u = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) / det;
        const double v = ((c.x() - x) * (a.y() - y) - (c.y() - y) * (a.x() - x)) / det;
        const double w = 1.0 - u - v;
        const double slack = -1e-12;
        if (u < slack || v < slack || w < slack) continue;
        const double z = u * a.z() + v * b.z() + w * c.z();
        double& cell = map.at(col, row);
        if (std::isnan(cell) || z > cell) cell = z;
      }
    }
  });
  return map;
}

std::vector<uint16_t> encodeHeightMap(const HeightMap& map, double zMin, double zMax) {
  std::vector<uint16_t> out(map.z.size(), 0);
  const double range = zMax > zMin ? zMax - zMin : 1.0;
  for (int row = 0; row < map.height; ++row)
    for (int col = 0; col < map.width; ++col) {
      const double z = map.at(col, row);
      if (std::isnan(z)) continue;
      const double t = std::clamp((z - zMin) / range, 0.0, 1.0);
      out[static_cast<size_t>(map.height - 1 - row) * map.width + col] =
          static_cast<uint16_t>(1 + std::lround(t * 65534.0));
    }
  return out;
}

nlohmann::json heightMapJson(const HeightMap& map, double zMin, double zMax, const std::string& image,
                             const nlohmann::json& frame, const std::string& units) {
  return {{"format", "parting-heightmap"},
          {"version", 1},
          {"image", image},
          {"width", map.width},
          {"height", map.height},
          {"pixel_size", map.pixelSize},
          {"origin", {map.origin.x(), map.origin.y()}},
          {"z_min", zMin},
          {"z_max", zMax},
          {"encoding",
           "16-bit greyscale; 0 = no surface (outside the part); v >= 1 is height z_min + (v - 1) * (z_max - z_min) / "
           "65534; the PNG's row 0 is the largest y: pixel (col, row) has its centre at x = origin[0] + (col + 0.5) * "
           "pixel_size, y = origin[1] + (height - row - 0.5) * pixel_size; heights are surface heights at pixel centres"},
          {"frame", frame},
          {"units", units}};
}

}  // namespace parting
