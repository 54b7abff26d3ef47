// --process mill (core/mill.h) on generated parts with known answers: the
// height map of a hemisphere, the drop-cutter on planes and a spike, narrow
// and wide grooves (unreachable area against the analytic one), the stock
// solids (core/solid_check.h), and the G-code read back by a parser of the
// test's own and sampled densely against the part surface.
#include "core/drop_cutter.h"
#include "core/gcode.h"
#include "core/height_map.h"
#include "core/mill.h"
#include "core/mill_check.h"
#include "core/height_field_solid.h"
#include "core/png16.h"
#include "core/reachability.h"
#include "core/solid_check.h"
#include "tests/support.h"

#include <gtest/gtest.h>
#include <stb_image.h>

#include <cmath>
#include <fstream>
#include <sstream>

using namespace parting;

namespace {

/// A terrain extruded along y: the profile (x, z) points left to right
/// (vertical steps allowed: equal x), `rows` rows of quads over [0, length].
/// Faces are counter-clockwise seen from +z (walls face into the groove).
TriMesh extrudeProfile(const std::vector<Vec2>& profile, double length, int rows) {
  TriMesh m;
  const int n = static_cast<int>(profile.size());
  for (int j = 0; j <= rows; ++j)
    for (const Vec2& p : profile) m.V.emplace_back(p.x(), length * j / rows, p.y());
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n + 1, d = a + n;
      m.F.push_back({a, b, c});
      m.F.push_back({a, c, d});
    }
  return m;
}

/// Flat top at z = top from x = -half to half with a groove profile in the middle.
std::vector<Vec2> withFlanks(std::vector<Vec2> groove, double half, double top) {
  groove.insert(groove.begin(), Vec2(-half, top));
  groove.emplace_back(half, top);
  return groove;
}

/// Area of the faces whose centroid lies in y in [y0, y1] and are unreachable, weighted.
double unreachableAreaIn(const TriMesh& m, const Reachability& r, double y0, double y1) {
  double area = 0.0;
  for (int f = 0; f < m.numFaces(); ++f) {
    const double y = (m.V[m.F[f][0]].y() + m.V[m.F[f][1]].y() + m.V[m.F[f][2]].y()) / 3.0;
    if (y > y0 && y < y1) area += faceArea(m, f) * r.faceFraction[f];
  }
  return area;
}

/// The test's own G-code reader: G0/G1 with absolute X Y Z, ';' comments.
std::vector<Vec3> parsePositions(const std::string& gcode, int* unknownWords) {
  std::vector<Vec3> points;
  std::istringstream in(gcode);
  std::string line;
  Vec3 pos = Vec3::Zero();
  *unknownWords = 0;
  while (std::getline(in, line)) {
    line = line.substr(0, line.find(';'));
    std::istringstream words(line);
    std::string w;
    bool moved = false;
    while (words >> w) {
      const char c = w[0];
      const double v = std::stod(w.substr(1));
      if (c == 'X' || c == 'Y' || c == 'Z') pos[c - 'X'] = v, moved = true;
      else if (!(c == 'G' || c == 'F' || c == 'M')) ++*unknownWords;
    }
    if (moved) points.push_back(pos);
  }
  return points;
}

/// Deepest intrusion of the ball (tip positions `path`, linear moves) into
/// `surface`, sampled every `step`; also the lowest tip.
double deepestIntrusion(const std::vector<Vec3>& path, const TriMesh& surface, double r, double step, double* lowest) {
  double worst = -r;
  *lowest = INFINITY;
  for (size_t i = 1; i < path.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil((path[i] - path[i - 1]).norm() / step)));
    for (int k = 0; k <= n; ++k) {
      const Vec3 tip = path[i - 1] + (path[i] - path[i - 1]) * (double(k) / n);
      *lowest = std::min(*lowest, tip.z());
      const Vec3 c = tip + Vec3(0, 0, r);
      double d2 = INFINITY;
      for (const Face& t : surface.F) {
        const Vec3& a = surface.V[t[0]];
        if (std::abs(a.x() - c.x()) > 3 * r + 0.1 || std::abs(a.y() - c.y()) > 3 * r + 0.1) continue;  // far
        d2 = std::min(d2, (closestPointOnTriangle(c, a, surface.V[t[1]], surface.V[t[2]]) - c).squaredNorm());
      }
      worst = std::max(worst, r - std::sqrt(d2));
    }
  }
  return worst;
}

MillSettings settingsFor(double radius) {
  MillOptions o;
  o.toolRadius = radius;
  return resolveMillOptions(o, 1.0);
}

}  // namespace

TEST(HeightMap, HemisphereMatchesTheAnalyticHeight) {
  const TriMesh hemi = test::makeHemisphere(32, 128, 1.0);
  const double px = 0.02;
  const HeightMap map = rasterizeHeightMap(hemi, Vec2(-1, -1), px, 100, 100);
  int inside = 0;
  for (int row = 0; row < map.height; ++row)
    for (int col = 0; col < map.width; ++col) {
      const Vec2 c = map.centre(col, row);
      const double rho = c.norm();
      if (rho > 0.999) {
        EXPECT_TRUE(std::isnan(map.at(col, row)) || rho < 1.0) << c.transpose();
        continue;
      }
      if (rho > 0.95) continue;  // the polygonal rim
      ++inside;
      // The facets lie below the sphere by at most the sagitta of a 1.4-degree arc.
      EXPECT_NEAR(map.at(col, row), std::sqrt(1 - rho * rho), 3e-3) << c.transpose();
    }
  EXPECT_GT(inside, 6000);

  // Through the 16-bit PNG, decoded by stb_image: 0 outside, the mapping inside.
  const std::string dir = test::scratchDir("mill_heightmap");
  writePng16(dir + "/h.png", map.width, map.height, encodeHeightMap(map, 0.0, 1.0));
  int w = 0, h = 0, channels = 0;
  stbi_us* pixels = stbi_load_16((dir + "/h.png").c_str(), &w, &h, &channels, 1);
  ASSERT_NE(pixels, nullptr) << stbi_failure_reason();
  ASSERT_EQ(w, 100);
  ASSERT_EQ(h, 100);
  EXPECT_EQ(pixels[0], 0);  // the corner pixel is outside the hemisphere
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      const double z = map.at(col, h - 1 - row);  // PNG row 0 = largest y
      const int v = pixels[row * w + col];
      if (std::isnan(z)) {
        EXPECT_EQ(v, 0);
      } else {
        ASSERT_GE(v, 1);
        EXPECT_NEAR((v - 1) / 65534.0, z, 1.0 / 65534);
      }
    }
  stbi_image_free(pixels);
}

TEST(DropCutter, FlatPlaneGivesThePlaneHeight) {
  const TriMesh plane = extrudeProfile({Vec2(-2, 0.3), Vec2(0, 0.3), Vec2(2, 0.3)}, 4.0, 8);
  const DropCutter cutter(plane, 0.25);
  for (double x = -1.5; x <= 1.5; x += 0.173)
    for (double y = 0.5; y <= 3.5; y += 0.191) EXPECT_NEAR(cutter.tipHeight(x, y), 0.3, 1e-12) << x << " " << y;
  EXPECT_EQ(cutter.tipHeight(5.0, 2.0), -INFINITY);  // out of reach
  // At the edge x = 2, moving out by d: the ball rests on the edge, tip at 0.3 + sqrt(r^2 - d^2) - r.
  EXPECT_NEAR(cutter.tipHeight(2.1, 2.0), 0.3 + std::sqrt(0.0625 - 0.01) - 0.25, 1e-12);
}

TEST(DropCutter, TiltedPlaneAndSpikeKnownAnswers) {
  // Plane z = x tan(30 deg): the ball touches it at its normal, tip r (1/cos - 1) above the plane.
  const double t = std::tan(M_PI / 6), r = 0.2;
  const TriMesh tilted = extrudeProfile({Vec2(-2, -2 * t), Vec2(2, 2 * t)}, 4.0, 4);
  const DropCutter onPlane(tilted, r);
  for (double x = -1.0; x <= 1.0; x += 0.25)
    EXPECT_NEAR(onPlane.tipHeight(x, 2.0), x * t + r * (1 / std::cos(M_PI / 6) - 1), 1e-12);
  // A single tall vertex (a pyramid): near its apex the ball rests on the point.
  TriMesh spike;
  spike.V = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, {0, 0, 5}};
  spike.F = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  const DropCutter onSpike(spike, r);
  EXPECT_NEAR(onSpike.tipHeight(0.05, 0.02), 5 + std::sqrt(r * r - 0.0029) - r, 1e-12);
}

TEST(Reachability, NarrowVGrooveMatchesTheAnalyticArea) {
  // A V-groove with flanks 20 degrees from vertical: the ball sits touching
  // both flanks at r / tan(20) from the apex; below that nothing touches the
  // flanks. With the tolerance, points within about sqrt(2 r tol) of the
  // contact count as reached (the resting ball passes that close).
  const double r = 1.0, beta = 20.0 * M_PI / 180.0, depth = 4.0, half = depth * std::tan(beta);
  const double length = 12.0;
  const TriMesh m = extrudeProfile(withFlanks({Vec2(-half, depth), Vec2(0, 0), Vec2(half, depth)}, 3.0, depth), length, 48);
  const DropCutter cutter(m, r);
  ReachabilityOptions o;
  o.tolerance = 0.02 * r;
  o.sampleSpacing = r / 8;
  o.maxSamplesPerFace = 1024;
  const Reachability reach = analyzeReachability(m, cutter, o);
  const double contact = r / std::tan(beta), band = std::sqrt(2 * r * o.tolerance);
  const double expected = 2 * (contact - band) * (length / 2);  // the middle half, away from the open ends
  const double measured = unreachableAreaIn(m, reach, length / 4, 3 * length / 4);
  EXPECT_NEAR(measured, expected, 0.04 * expected) << "flank length to the contact " << contact;
  // The flat top is reached everywhere.
  for (int f = 0; f < m.numFaces(); ++f)
    if (std::abs(faceNormal(m, f).z() - 1.0) < 1e-12) EXPECT_EQ(reach.faceFraction[f], 0.0) << f;
}

TEST(Reachability, SlotNarrowerThanTheToolIsUnreachableAWideTroughIsNot) {
  const double r = 1.0, length = 12.0;
  // A slot of width r (the tool is 2r wide) and depth r with vertical walls:
  // floor and walls are out of reach (but for the rims).
  const double w = r, d = r;
  const TriMesh slot = extrudeProfile(
      withFlanks({Vec2(-w / 2, 2), Vec2(-w / 2, 2 - d), Vec2(w / 2, 2 - d), Vec2(w / 2, 2)}, 2.0, 2), length, 24);
  ReachabilityOptions o;
  o.tolerance = 0.02 * r;
  o.sampleSpacing = r / 8;
  o.maxSamplesPerFace = 1024;
  const Reachability narrow = analyzeReachability(slot, DropCutter(slot, r), o);
  const double expected = (w + 2 * d) * (length / 2);
  EXPECT_NEAR(unreachableAreaIn(slot, narrow, length / 4, 3 * length / 4), expected, 0.04 * expected);

  // A round trough of radius 2r (semicircle, 64 facets): the ball fits everywhere.
  std::vector<Vec2> arc;
  for (int i = 0; i <= 64; ++i) {
    const double a = M_PI + M_PI * i / 64;
    arc.emplace_back(2 * r * std::cos(a), 3 + 2 * r * std::sin(a));
  }
  const TriMesh trough = extrudeProfile(withFlanks(arc, 3.0, 3), length, 24);
  const Reachability wide = analyzeReachability(trough, DropCutter(trough, r), o);
  EXPECT_LT(wide.unreachableArea, 1e-3 * wide.area) << wide.unreachableArea << " of " << wide.area;
}

TEST(MillStock, SolidsPassTheSolidCheck) {
  // The hemisphere, a slot with steep walls, and a terrain with a hole. (Exactly
  // vertical faces flatten to zero-area base faces; see README "Limitations".)
  const TriMesh hemi = test::makeHemisphere(12, 48, 1.0);
  const TriMesh slot = extrudeProfile(
      withFlanks({Vec2(-0.5, 2), Vec2(-0.45, 1), Vec2(0.45, 1), Vec2(0.5, 2)}, 3.0, 2), 6.0, 6);
  TriMesh annulus;  // a square ring: a footprint with a hole
  for (int k = 0; k < 4; ++k) {
    const double a = k * M_PI / 2;
    annulus.V.emplace_back(2 * std::cos(a), 2 * std::sin(a), 1.0);
    annulus.V.emplace_back(std::cos(a), std::sin(a), 1.5);
  }
  for (int k = 0; k < 4; ++k) {
    const int o0 = 2 * k, i0 = 2 * k + 1, o1 = 2 * ((k + 1) % 4), i1 = o1 + 1;
    annulus.F.push_back({o0, o1, i1});
    annulus.F.push_back({o0, i1, i0});
  }
  for (const TriMesh* part : std::vector<const TriMesh*>{&hemi, &slot, &annulus}) {
    const TriMesh solid = millStock(*part, -0.5);
    const SolidReport r = checkSolid(solid);
    EXPECT_TRUE(r.ok()) << r.problem;
    EXPECT_GT(r.volume, 0.0);
  }
  // The checker itself: an open surface, an inside-out box, two overlapping boxes.
  EXPECT_FALSE(checkSolid(hemi).closed);
  TriMesh inverted = test::makeBox(1, 1, 1);
  for (Face& t : inverted.F) std::swap(t[1], t[2]);
  const SolidReport inv = checkSolid(inverted);
  EXPECT_TRUE(inv.closed);
  EXPECT_FALSE(inv.outward);
  TriMesh two = test::makeBox(1, 1, 1);
  const TriMesh other = test::makeBox(1, 1, 1);
  const int n = two.numVertices();
  for (const Vec3& p : other.V) two.V.push_back(p + Vec3(0.5, 0.3, 0.2));
  for (const Face& t : other.F) two.F.push_back({t[0] + n, t[1] + n, t[2] + n});
  const SolidReport both = checkSolid(two);
  EXPECT_TRUE(both.closed);
  EXPECT_FALSE(both.noSelfIntersections);
  EXPECT_FALSE(both.ok());
}

TEST(MillPart, GcodeNeverGougesAndStaysAboveTheBase) {
  // A bump with a narrow V-groove across it, milled along +z.
  TriMesh bump;
  const int n = 40;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = 2.0 * i / n - 1, y = 2.0 * j / n - 1;
      const double groove = std::max(0.0, 0.15 - 3.0 * std::abs(x - 0.3));
      bump.V.emplace_back(x, y, 0.6 * std::exp(-3 * (x * x + y * y)) - groove);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      bump.F.push_back({a, a + 1, a + n + 2});
      bump.F.push_back({a, a + n + 2, a + n + 1});
    }
  const MillSettings s = settingsFor(0.05);
  const MilledPart m = millPart(bump, Vec3::UnitZ(), s);
  EXPECT_TRUE(m.solidCheck.ok()) << m.solidCheck.problem;
  // The groove (flanks at 18 degrees from vertical, 0.16 long: the ball touches
  // them 3r = 0.15 from the apex) is out of reach, and nothing else is.
  EXPECT_GT(m.reach.unreachableArea, 0.3);
  for (int f = 0; f < bump.numFaces(); ++f) {
    const double x = (bump.V[bump.F[f][0]].x() + bump.V[bump.F[f][1]].x() + bump.V[bump.F[f][2]].x()) / 3.0;
    if (m.reach.faceFraction[f] > 0.0) EXPECT_LT(std::abs(x - 0.3), 0.1) << "face " << f;
  }

  GcodeHeader h;
  h.title = "test";
  h.toolRadius = s.toolRadius, h.stepover = s.stepover, h.feed = s.feed, h.plungeFeed = s.plungeFeed;
  h.safeZ = m.safeZ, h.units = "mm";
  const std::string text = writeGcode(m.toolpath, h);
  EXPECT_NE(text.find("G21"), std::string::npos);
  int unknown = 0;
  std::vector<Vec3> path = parsePositions(text, &unknown);
  EXPECT_EQ(unknown, 0);
  ASSERT_GT(path.size(), 100u);
  path.erase(path.begin());  // the first move is the rapid to the safe height from wherever the machine is
  double lowest = 0.0;
  const double depth = deepestIntrusion(path, m.surface, s.toolRadius, s.toolRadius / 8, &lowest);
  EXPECT_LE(depth, s.tolerance) << "the ball enters the part surface";
  EXPECT_GE(lowest, -1e-6) << "the tool goes below the base plane";
  // The finishing pass actually follows the surface: at the bump's top the tip is on it.
  const Vec3 top = m.frame.toFrame(Vec3(0, 0, 0.6));
  double nearest = INFINITY;
  for (const Vec3& p : path)
    if ((p.head<2>() - top.head<2>()).norm() < s.stepover) nearest = std::min(nearest, std::abs(p.z() - top.z()));
  EXPECT_LT(nearest, 0.01);
  // core's parser reads the same moves.
  const std::vector<GcodeMove> moves = parseGcodeMoves(text, "test");
  EXPECT_EQ(moves.size(), path.size() + 1);
}

TEST(MillPart, SteepShouldersBetweenSamplesDoNotGouge) {
  // A mesa whose flank steepens on the way down (a shoulder at 72..78
  // degrees, then 87 degrees to the base, as on spot's first part): rolling
  // off it, the drop-cutter height within one sample interval is a hump above
  // the chord followed by a drop below it, so the chord can meet the exact
  // height at the interval's midpoint while the ball cuts into the shoulder.
  // Turned about z so that each raster line crosses the flank at another
  // phase of the samples; several shoulder heights, angles and turns (the old
  // midpoint test let 9 of these 18 through with intrusions up to 1.7 x the
  // tolerance). Radius, stepover, sample step and tolerance as --process mill
  // resolves them; the G-code is judged as `parting check` judges it.
  const double r = 0.03, base = r, top = 0.15;
  const MillSettings ms = settingsFor(r);
  for (const double mid : {0.09, 0.1, 0.11})
    for (const double shoulderAngle : {72.0, 75.0, 78.0})
      for (const double turn : {0.2, 0.28}) {
        const double shoulder = 1.0 / std::tan(shoulderAngle * M_PI / 180), steep = 1.0 / std::tan(87.0 * M_PI / 180);
        const double x1 = 0.2, x2 = x1 + (top - mid) * shoulder, x3 = x2 + (mid - base) * steep;
        TriMesh mesa = extrudeProfile({Vec2(-x3 - 0.1, base), Vec2(-x3, base), Vec2(-x2, mid), Vec2(-x1, top),
                                       Vec2(x1, top), Vec2(x2, mid), Vec2(x3, base), Vec2(x3 + 0.1, base)},
                                      1.0, 4);
        const double c = std::cos(turn), s = std::sin(turn);
        for (Vec3& p : mesa.V) p = Vec3(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z());
        Vec2 lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
        for (const Vec3& p : mesa.V) lo = lo.cwiseMin(p.head<2>()), hi = hi.cwiseMax(p.head<2>());
        ToolpathOptions o;
        o.stepover = ms.stepover;
        o.sampleStep = ms.sampleStep;
        o.tolerance = ms.tolerance;
        o.floorZ = 0.0;
        o.min = lo - Vec2::Constant(1.05 * r);
        o.max = hi + Vec2::Constant(1.05 * r);
        const DropCutter cutter(mesa, r);
        GcodeHeader h;
        h.title = "mesa";
        h.toolRadius = r, h.stepover = o.stepover, h.feed = 1000, h.plungeFeed = 300, h.safeZ = top + 2 * r;
        std::vector<GcodeMove> moves = parseGcodeMoves(writeGcode(rasterToolpath(cutter, o), h), "mesa");
        moves.erase(moves.begin());  // from wherever the machine is to the safe height
        double lowest = 0.0;
        const double depth = maxBallPenetration(moves, mesa, r, r * kGougeCheckSpacing, &lowest);
        const std::string what = "shoulder at z " + std::to_string(mid) + ", " + std::to_string(shoulderAngle) +
                                 " degrees, turned " + std::to_string(turn) + ": " + std::to_string(moves.size()) +
                                 " moves";
        EXPECT_LE(depth, o.tolerance) << what;
        EXPECT_GE(lowest, -1e-6) << what;
        // Without a flood of moves: fewer moves than raw samples (width / sample step a line).
        const double lines = (o.max.y() - o.min.y()) / o.stepover + 1;
        EXPECT_LT(static_cast<double>(moves.size()), lines * (o.max.x() - o.min.x()) / o.sampleStep) << what;
      }
}

TEST(MillPart, RejectsAbsurdParameters) {
  MillOptions o;
  o.toolRadius = -1.0;
  EXPECT_THROW(validateMillOptions(o), InputError);
  o.toolRadius = std::nan("");
  EXPECT_THROW(validateMillOptions(o), InputError);
  o.toolRadius = 1.0;
  o.stepover = 0.0;
  EXPECT_THROW(validateMillOptions(o), InputError);
  o.stepover = 3.0;  // wider than the tool
  EXPECT_THROW(validateMillOptions(o), InputError);
  o.stepover = 0.5;
  o.feed = 0.0;
  EXPECT_THROW(validateMillOptions(o), InputError);
  o.feed = 100.0;
  EXPECT_NO_THROW(validateMillOptions(o));
}
