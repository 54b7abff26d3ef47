// The footprint offset behind `--clearance` (core/footprint_offset.h): on
// height fields whose footprint is known (a square, a square with a hole, a
// disc with a jagged rim), the grown surface is a height field over the
// footprint offset by the clearance, and its mold block a valid solid.
#include "core/footprint_offset.h"

#include "core/height_field_solid.h"
#include "core/parts.h"
#include "core/solid_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace parting {
namespace {

// z = h(x, y) over an n x n grid on [0, 1]^2, faces counter-clockwise from +z;
// `keep` drops the grid cells it rejects (a hole).
TriMesh heightGrid(int n, const std::function<double(double, double)>& h,
                   const std::function<bool(int, int)>& keep = [](int, int) { return true; }) {
  TriMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.V.emplace_back(double(i) / n, double(j) / n, h(double(i) / n, double(j) / n));
  const auto id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (!keep(i, j)) continue;
      m.F.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.F.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  // Without the vertices no face uses (the hole's).
  return extractPartMesh(m, std::vector<int>(m.F.size(), 0), 0);
}

double signedArea2D(const TriMesh& m, const Face& t) {
  const Vec3 &a = m.V[t[0]], &b = m.V[t[1]], &c = m.V[t[2]];
  return 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()));
}

double projectedArea(const TriMesh& m) {
  double a = 0.0;
  for (const Face& t : m.F) a += signedArea2D(m, t);
  return a;
}

// Distance in the plane from p to the boundary of the unit square.
double distanceOutsideUnitSquare(const Vec3& p) {
  const double dx = std::max({0.0, -p.x(), p.x() - 1.0}), dy = std::max({0.0, -p.y(), p.y() - 1.0});
  return std::hypot(dx, dy);
}

// Every band vertex has the height of the nearest boundary vertex (brute
// force over the surface's boundary), lowered by `lift`.
void expectBandHeights(const TriMesh& surface, const TriMesh& grown, double lift) {
  std::vector<int> boundary;
  for (const auto& [a, b] : boundaryEdges(surface)) boundary.push_back(a);
  for (int v = surface.numVertices(); v < grown.numVertices(); ++v) {
    int best = boundary[0];
    for (const int b : boundary)
      if ((surface.V[b] - grown.V[v]).head<2>().norm() < (surface.V[best] - grown.V[v]).head<2>().norm()) best = b;
    EXPECT_NEAR(grown.V[v].z(), surface.V[best].z() - lift, 1e-12) << "band vertex " << v;
  }
}

void expectHeightFieldWithValidBlock(const TriMesh& grown) {
  for (const Face& t : grown.F) ASSERT_GT(signedArea2D(grown, t), 0.0) << "a face is not counter-clockwise from +z";
  double top = -1e300;
  for (const Vec3& p : grown.V) top = std::max(top, p.z());
  const SolidReport check = checkSolid(moldBlock(grown, top + 0.5));
  EXPECT_TRUE(check.ok()) << check.problem;
}

TEST(FootprintOffset, ASquareGrowsByTheClearanceWithMitredCorners) {
  const TriMesh surface = heightGrid(10, [](double x, double y) { return 0.2 * x * y; });
  const double c = 0.05;
  std::string problem;
  const auto grown = offsetFootprintSurface(surface, c, c, &problem);
  ASSERT_TRUE(grown) << problem;
  expectHeightFieldWithValidBlock(*grown);
  // Mitred: the offset of a square is the square grown by c on every side.
  EXPECT_NEAR(projectedArea(*grown), (1 + 2 * c) * (1 + 2 * c), 1e-6);
  ASSERT_GT(grown->numVertices(), surface.numVertices());
  for (int v = surface.numVertices(); v < grown->numVertices(); ++v) {
    const double d = distanceOutsideUnitSquare(grown->V[v]);
    EXPECT_GE(d, c * (1 - 1e-6));
    EXPECT_LE(d, 2 * c);  // the miter limit
  }
  // The surface itself and the band are lowered by the lift.
  for (int v = 0; v < surface.numVertices(); ++v) EXPECT_DOUBLE_EQ(grown->V[v].z(), surface.V[v].z() - c);
  expectBandHeights(surface, *grown, c);
  EXPECT_EQ(std::vector<Face>(grown->F.begin(), grown->F.begin() + surface.numFaces()), surface.F);
}

TEST(FootprintOffset, AHoleShrinksByTheClearanceAndASmallOneCloses) {
  // A 12 x 12 grid without its middle 4 x 4 cells: a hole of side 1/3.
  const auto keep = [](int i, int j) { return !(i >= 4 && i < 8 && j >= 4 && j < 8); };
  const TriMesh surface = heightGrid(12, [](double, double) { return 0.0; }, keep);
  const double side = 1.0 / 3.0;
  std::string problem;
  const auto grown = offsetFootprintSurface(surface, 0.04, 1e-3, &problem);
  ASSERT_TRUE(grown) << problem;
  expectHeightFieldWithValidBlock(*grown);
  const double hole = std::pow(side - 2 * 0.04, 2);
  EXPECT_NEAR(projectedArea(*grown), std::pow(1 + 2 * 0.04, 2) - hole, 1e-6);
  // Half the hole's side closes it: the footprint grown is a full square.
  const auto closed = offsetFootprintSurface(surface, 0.2, 1e-3, &problem);
  ASSERT_TRUE(closed) << problem;
  expectHeightFieldWithValidBlock(*closed);
  EXPECT_NEAR(projectedArea(*closed), 1.4 * 1.4, 1e-6);
}

TEST(FootprintOffset, AJaggedRimStillGivesAValidBlock) {
  // A disc whose rim zig-zags by more than the clearance: moving the rim's
  // vertices outward would fold the band; the offset does not.
  TriMesh surface;
  const int rim = 400;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jag(0.0, 0.06);
  surface.V.emplace_back(0, 0, 0.3);
  for (int k = 0; k < rim; ++k) {
    const double a = 2 * M_PI * k / rim, r = 1.0 - (k % 2 ? jag(rng) : 0.0);
    surface.V.emplace_back(r * std::cos(a), r * std::sin(a), 0.1 * std::sin(5 * a));
  }
  for (int k = 0; k < rim; ++k) surface.F.push_back({0, 1 + k, 1 + (k + 1) % rim});
  std::string problem;
  const auto grown = offsetFootprintSurface(surface, 0.05, 0.05, &problem);
  ASSERT_TRUE(grown) << problem;
  expectHeightFieldWithValidBlock(*grown);
  expectBandHeights(surface, *grown, 0.05);
  // Every band vertex on the offset rim lies at least the clearance out of
  // the outermost rim radius' inner circle, and within twice the clearance
  // plus the jag of the unit circle.
  for (int v = surface.numVertices(); v < grown->numVertices(); ++v) {
    const double r = grown->V[v].head<2>().norm();
    EXPECT_GT(r, 0.94 + 0.05 - 1e-9);
    EXPECT_LT(r, 1.0 + 2 * 0.05 + 1e-9);
  }
}

TEST(FootprintOffset, ReportsWhatItCannotOffset) {
  const TriMesh surface = heightGrid(4, [](double, double) { return 0.0; });
  std::string problem;
  EXPECT_FALSE(offsetFootprintSurface(surface, 0.0, 0.0, &problem));
  EXPECT_NE(problem.find("positive"), std::string::npos);
  // Two squares touching at a corner: their loops share a vertex.
  TriMesh bow = heightGrid(2, [](double, double) { return 0.0; }, [](int i, int j) { return i == j; });
  EXPECT_FALSE(offsetFootprintSurface(bow, 0.1, 0.1, &problem));
  EXPECT_FALSE(problem.empty());
}

}  // namespace
}  // namespace parting
