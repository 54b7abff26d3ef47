// `parting check` (core/check.h): the in-memory checks on hand-made meshes with
// known answers, and whole output directories written by a small writer here.
#include "core/check.h"

#include "core/mesh_io.h"
#include "core/projection.h"
#include "tests/support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>

namespace parting {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- generators

// The faces `faces` of m as their own mesh, vertices re-indexed in first-use order.
TriMesh subMesh(const TriMesh& m, const std::vector<int>& faces) {
  TriMesh out;
  std::map<int, int> index;
  for (int f : faces) {
    Face t;
    for (int k = 0; k < 3; ++k) {
      auto [it, isNew] = index.emplace(m.F[f][k], out.numVertices());
      if (isNew) out.V.push_back(m.V[m.F[f][k]]);
      t[k] = it->second;
    }
    out.F.push_back(t);
  }
  return out;
}

TriMesh shifted(TriMesh m, const Vec3& by) {
  for (Vec3& p : m.V) p += by;
  return m;
}

TriMesh merged(const TriMesh& a, const TriMesh& b) {
  TriMesh out = a;
  for (const Vec3& p : b.V) out.V.push_back(p);
  for (const Face& f : b.F) out.F.push_back({f[0] + a.numVertices(), f[1] + a.numVertices(), f[2] + a.numVertices()});
  return out;
}

// A flat length x width rectangle in z = 0 facing +z, rotated by `angle` about z.
TriMesh makeRectangle(double length, double width, double angle) {
  TriMesh m;
  const Vec2 u(std::cos(angle), std::sin(angle)), v(-std::sin(angle), std::cos(angle));
  for (auto [a, b] : {std::pair{0.0, 0.0}, {length, 0.0}, {length, width}, {0.0, width}}) {
    const Vec2 p = a * u + b * v;
    m.V.push_back({p.x(), p.y(), 0.0});
  }
  m.F = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

const CheckItem& itemNamed(const std::vector<CheckItem>& items, const std::string& name) {
  for (const CheckItem& item : items)
    if (item.name == name) return item;
  static const CheckItem none{"none", false, "no such item"};
  ADD_FAILURE() << "no item " << name;
  return none;
}

// ---------------------------------------------------------------- a fake output directory

struct FakePart {
  TriMesh mesh;
  Vec3 direction;
};

struct FakeOutput {
  TriMesh input;
  std::vector<int> labels;
  std::vector<FakePart> parts;
  TriMesh deformed;
  bool shell = true;
  std::optional<Vec3> buildVolume;
};

void writeBinaryStl(const std::string& path, const TriMesh& m) {
  std::ofstream out(path, std::ios::binary);
  const char header[80] = "parting test";
  out.write(header, 80);
  const uint32_t n = m.numFaces();
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (int f = 0; f < m.numFaces(); ++f) {
    float data[12] = {};
    for (int k = 0; k < 3; ++k)
      for (int x = 0; x < 3; ++x) data[3 + 3 * k + x] = static_cast<float>(m.V[m.F[f][k]][x]);
    out.write(reinterpret_cast<const char*>(data), sizeof data);
    out.write("\0\0", 2);
  }
}

// Writes input.obj and out/ (result.json, labels.txt, deformed.obj, part_NN.obj/.stl)
// under a scratch directory; returns {input path, output dir}.
std::pair<std::string, std::string> writeOutput(const std::string& name, const FakeOutput& o) {
  const fs::path root = test::scratchDir("check_" + name), dir = root / "out";
  fs::create_directories(dir);
  test::writeMeshFile((root / "input.obj").string(), o.input);
  test::writeMeshFile((dir / "deformed.obj").string(), o.deformed);
  nlohmann::json parts = nlohmann::json::array();
  for (size_t i = 0; i < o.parts.size(); ++i) {
    char file[32];
    std::snprintf(file, sizeof file, "part_%02zu", i);
    test::writeMeshFile((dir / (std::string(file) + ".obj")).string(), o.parts[i].mesh);
    writeBinaryStl((dir / (std::string(file) + ".stl")).string(), o.parts[i].mesh);
    const Vec3& d = o.parts[i].direction;
    parts.push_back({{"id", i}, {"direction", {d.x(), d.y(), d.z()}}, {"faces", o.parts[i].mesh.numFaces()},
                     {"file", std::string(file) + ".obj"}, {"stl", std::string(file) + ".stl"}});
  }
  nlohmann::json volume = nullptr;
  if (o.buildVolume) volume = {o.buildVolume->x(), o.buildVolume->y(), o.buildVolume->z()};
  const nlohmann::json result = {
      {"format", "parting-result"},
      {"version", 1},
      {"input", {{"path", (root / "input.obj").string()}, {"triangles", o.input.numFaces()}}},
      {"parameters", {{"gamma", 0.05}, {"lambda", 1000.0}, {"shell", o.shell}, {"build_volume", volume}}},
      {"parts", parts}};
  std::ofstream((dir / "result.json").string()) << result.dump(2);
  std::ofstream labels((dir / "labels.txt").string());
  for (int l : o.labels) labels << l << '\n';
  return {(root / "input.obj").string(), dir.string()};
}

// A UV sphere split at its equator: part 0 the upper half along +z, part 1 the lower along -z.
FakeOutput sphereSplit() {
  FakeOutput o;
  o.input = o.deformed = test::makeSphere(16, 32);
  std::vector<int> upper, lower;
  for (int f = 0; f < o.input.numFaces(); ++f) {
    const bool up = (o.input.V[o.input.F[f][0]] + o.input.V[o.input.F[f][1]] + o.input.V[o.input.F[f][2]]).z() > 0;
    (up ? upper : lower).push_back(f);
    o.labels.push_back(up ? 0 : 1);
  }
  o.parts = {{subMesh(o.input, upper), Vec3::UnitZ()}, {subMesh(o.input, lower), -Vec3::UnitZ()}};
  return o;
}

CheckReport checkFake(const std::string& name, const FakeOutput& o, CheckOptions options = {}) {
  const auto [input, dir] = writeOutput(name, o);
  options.hausdorffSamples = 20000;
  return checkOutputDirectory(input, dir, options);
}

// ---------------------------------------------------------------- C1

TEST(CheckC1, FoldOfOneMillionthFailsExactZeroPasses) {
  // n = (0, -1, -eps): leaning back by eps against d = +z.
  TriMesh m;
  m.V = {{0, 0, 0}, {1, 0, 0}, {0, -1e-6, 1}, {0, 1, 0}};
  m.F = {{0, 1, 3}, {0, 1, 2}};
  const CheckItem fold = checkC1(m, Vec3::UnitZ());
  EXPECT_FALSE(fold.ok);
  EXPECT_EQ(fold.violations, 1);
  EXPECT_NE(fold.detail.find("face 1"), std::string::npos) << fold.detail;
  m.V[2] = {0, 0, 1};  // vertical face: d.n == 0 exactly
  EXPECT_TRUE(checkC1(m, Vec3::UnitZ()).ok);
  m.V[2] = {0, 1e-6, 1};  // leaning forward
  EXPECT_TRUE(checkC1(m, Vec3::UnitZ()).ok);
}

TEST(CheckC1, HemisphereAndSphere) {
  EXPECT_TRUE(checkC1(test::makeHemisphere(), Vec3::UnitZ()).ok);
  const CheckItem sphere = checkC1(test::makeSphere(16, 32), Vec3::UnitZ());
  EXPECT_FALSE(sphere.ok);
  EXPECT_EQ(sphere.violations, 7 * 64 + 32);  // every face of the lower half: 7 bands and the south cap
  EXPECT_NE(sphere.detail.find("d.n/|n| = -0.99"), std::string::npos) << sphere.detail;  // worst: the south cap
}

// ---------------------------------------------------------------- C2

TEST(CheckC2, SpiralRampOfFigure2PassesC1FailsC2) {
  const TriMesh ramp = test::makeSpiralRamp(1.5);
  EXPECT_TRUE(checkC1(ramp, Vec3::UnitZ()).ok);
  const CheckItem c2 = checkC2(ramp, Vec3::UnitZ());
  EXPECT_FALSE(c2.ok);
  EXPECT_GT(c2.violations, 0);
  // One turn exactly does not overlap itself; 1.5 turns overlap along half a turn.
  EXPECT_TRUE(checkC2(test::makeSpiralRamp(0.9), Vec3::UnitZ()).ok);
}

TEST(CheckC2, TwoStackedSquaresOverlapInTwoPairs) {
  TriMesh lower = makeRectangle(1, 1, 0), upper = shifted(lower, {0, 0, 1});
  const TriMesh both = merged(lower, upper);
  const CheckItem c2 = checkC2(both, Vec3::UnitZ());
  EXPECT_FALSE(c2.ok);
  EXPECT_EQ(c2.violations, 2);  // each triangle with its copy; across the diagonal only an edge is shared
  EXPECT_TRUE(checkC2(both, Vec3::UnitX()).ok);  // seen from the side both project to segments
  EXPECT_TRUE(checkC2(test::makeHemisphere(), Vec3::UnitZ()).ok);
}

// Two faces of fandisk's flat side x = 0.0026, with a direction that lies in
// that plane but for a rounding residue of 1.5e-17 in x (a sampled direction,
// cos(pi/2)): both faces pass C1 (d.n = 1.5e-17 |n|), and their projections
// are slivers ~1e-17 wide whose orientation and overlap are rounding noise.
// Within C1's round-off tolerance a face is vertical: zero projected area,
// so it overlaps nothing (the same rule as a face seen exactly edge-on).
TEST(CheckC2, FacesVerticalUpToRoundOffOverlapNothing) {
  TriMesh side;
  const double x = 0.002599999999999991;
  side.V = {{x, 0.08384999999999998, 0.399},  {x, 0.10285, 0.39769999999999994},
            {x, 0.08555000000000001, 0.42107000000000006}, {x, 0.12174999999999997, 0.39670000000000005},
            {x, 0.12314999999999998, 0.41874999999999996}, {x, 0.10435, 0.41984}};
  side.F = {{0, 1, 2}, {3, 4, 5}};
  const Vec3 d(1.5085084659233228e-17, 0.12317906411657673, 0.9923844608635125);
  EXPECT_TRUE(checkC1(side, d).ok);
  const CheckItem c2 = checkC2(side, d);
  EXPECT_TRUE(c2.ok) << c2.detail;
  // Tilted out of the plane by more than the tolerance, the same two faces
  // are tested as usual (they are disjoint).
  EXPECT_TRUE(checkC2(side, Vec3(1e-6, 0.12317906411657673, 0.9923844608635125)).ok);
  // A vertical face does not hide a real overlap between two others.
  TriMesh lower = makeRectangle(1, 1, 0), upper = shifted(lower, {0, 0, 1});
  TriMesh withWall = merged(lower, upper);
  withWall.V.push_back({0.5, 0.5, 0});
  withWall.V.push_back({0.5, 0.6, 1});
  withWall.V.push_back({0.5, 0.5, 1});
  withWall.F.push_back({static_cast<int>(withWall.V.size()) - 3, static_cast<int>(withWall.V.size()) - 2,
                        static_cast<int>(withWall.V.size()) - 1});
  EXPECT_EQ(checkC2(withWall, Vec3::UnitZ()).violations, 2);
}

// ---------------------------------------------------------------- C3

// Two flat faces sharing the edge x in [0, 1] on the x axis: f (part 0, y < 0)
// and g (part 1, y > 0), both facing +z. t_f = +y, t_g = -y (Eq. 2).
std::vector<TriMesh> seamPair() {
  TriMesh f, g;
  f.V = {{0, 0, 0}, {0.5, -1, 0}, {1, 0, 0}};
  f.F = {{0, 1, 2}};
  g.V = {{1, 0, 0}, {0.5, 1, 0}, {0, 0, 0}};
  g.F = {{0, 1, 2}};
  return {f, g};
}

TEST(CheckC3, TangentsOfEquation2PointAwayFromTheFace) {
  const auto parts = seamPair();
  const auto seams = findPartSeams(parts);
  ASSERT_EQ(seams.size(), 1u);
  EXPECT_FALSE(seams[0].nonManifold);
  EXPECT_TRUE(seamTangent(parts[seams[0].part[0]], seams[0].face[0], seams[0].corner[0])
                  .isApprox(seams[0].part[0] == 0 ? Vec3::UnitY() : Vec3(-Vec3::UnitY())));
  EXPECT_TRUE(seamTangent(parts[0], 0, 2).isApprox(Vec3::UnitY()));  // edge (1,0,0) -> (0,0,0)
}

TEST(CheckC3, InterlockingPairFailsOnBothSides) {
  const auto parts = seamPair();
  // Part 1 leaves along (0,-1,1): into part 0's side. d_1.t_f = -1/sqrt2 < 0.
  const Vec3 lean = Vec3(0, -1, 1).normalized();
  EXPECT_TRUE(checkC1(parts[1], lean).ok);
  const auto bad = checkC3(parts, {Vec3::UnitZ(), lean});
  ASSERT_EQ(bad.size(), 2u);
  EXPECT_FALSE(bad[0].ok);
  EXPECT_FALSE(bad[1].ok);
  EXPECT_EQ(bad[0].violations, 1);
  EXPECT_NE(bad[0].detail.find("(0, 0, 0)"), std::string::npos) << bad[0].detail;
  // Leaning away from part 0 is fine; d.t == 0 exactly passes.
  const auto good = checkC3(parts, {Vec3::UnitZ(), Vec3(0, 1, 1).normalized()});
  EXPECT_TRUE(good[0].ok && good[1].ok) << good[0].detail;
  EXPECT_TRUE(checkC3(parts, {Vec3::UnitZ(), Vec3::UnitZ()})[0].ok);
}

TEST(CheckC3, SphereEquatorSeamsAreAllFound) {
  const FakeOutput o = sphereSplit();
  std::vector<TriMesh> parts = {o.parts[0].mesh, o.parts[1].mesh};
  EXPECT_EQ(findPartSeams(parts).size(), 32u);
  const auto ok = checkC3(parts, {Vec3::UnitZ(), -Vec3::UnitZ()});
  EXPECT_TRUE(ok[0].ok && ok[1].ok);
  // Swapping the directions makes every seam edge interlock.
  const auto swapped = checkC3(parts, {-Vec3::UnitZ(), Vec3::UnitZ()});
  EXPECT_EQ(swapped[0].violations, 32);
}

// ---------------------------------------------------------------- C4

TEST(CheckC4, VolumeSmallerThanThePartFails) {
  const TriMesh hemi = test::makeHemisphere(8, 32);  // 2 x 2 x 1
  EXPECT_TRUE(checkC4(hemi, Vec3::UnitZ(), {2.01, 2.01, 1.01}).ok);
  const CheckItem low = checkC4(hemi, Vec3::UnitZ(), {3, 3, 0.9});
  EXPECT_FALSE(low.ok);
  EXPECT_NE(low.detail.find("along d"), std::string::npos) << low.detail;
  EXPECT_FALSE(checkC4(hemi, Vec3::UnitZ(), {1.9, 3, 3}).ok);
  // Along x: 2 along d, a 2 x 1 half disc across it. Z limits the extent along d;
  // X and Y may be swapped (rotation about d).
  EXPECT_TRUE(checkC4(hemi, Vec3::UnitX(), {1.01, 2.01, 2.01}).ok);
  EXPECT_FALSE(checkC4(hemi, Vec3::UnitX(), {2.01, 2.01, 1.01}).ok);
}

TEST(CheckC4, ThinRectangleFitsOnlyWhenRotated) {
  // 1.3 x 0.05 in a unit square: no side-flush placement fits (1.3 > 1), the
  // diagonal one does ((1.3 + 0.05)/sqrt2 = 0.955).
  for (double angle : {0.0, 0.3, 1.0, 2.5}) {
    const TriMesh strip = makeRectangle(1.3, 0.05, angle);
    const BoxFit fit = fitBuildVolume(strip.V, Vec3::UnitZ(), {1, 1, 1});
    EXPECT_TRUE(fit.fits) << angle;
    EXPECT_LE(fit.extent.x(), 1.0 + 1e-9);
    EXPECT_LE(fit.extent.y(), 1.0 + 1e-9);
    EXPECT_TRUE(checkC4(strip, Vec3::UnitZ(), {1, 1, 1}).ok);
    EXPECT_FALSE(checkC4(makeRectangle(1.45, 0.05, angle), Vec3::UnitZ(), {1, 1, 1}).ok) << angle;
  }
  // X != Y: 1.2 x 0.3 never fits 1.25 x 0.25 (too wide), and fits 0.31 x 1.21 turned by 90 degrees.
  EXPECT_FALSE(fitBuildVolume(makeRectangle(1.2, 0.3, 0.4).V, Vec3::UnitZ(), {1.25, 0.25, 1}).fits);
  EXPECT_TRUE(fitBuildVolume(makeRectangle(1.2, 0.3, 0.4).V, Vec3::UnitZ(), {0.31, 1.21, 1}).fits);
}

// Carver's condition (Wetzel 2000): a p x q rectangle (p >= q) fits in a x b
// (a >= b) iff p <= a and q <= b, or p > a, q <= b and
// ((a+b)/(p+q))^2 + ((a-b)/(p-q))^2 >= 2.
double carverMargin(double p, double q, double a, double b) {
  if (p < q) std::swap(p, q);
  if (a < b) std::swap(a, b);
  if (p <= a && q <= b) return std::min(a - p, b - q);
  if (q > b) return b - q;
  return std::pow((a + b) / (p + q), 2) + std::pow((a - b) / (p - q), 2) - 2;
}

TEST(CheckC4, RectanglesAgreeWithCarversCondition) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0, fitting = 0;
  for (int i = 0; i < 3000; ++i) {
    const double p = 0.2 + 1.5 * unit(rng), q = 0.01 + 0.5 * unit(rng), a = 0.2 + unit(rng), b = 0.2 + unit(rng);
    const double margin = carverMargin(p, q, a, b);
    if (std::abs(margin) < 1e-6) continue;
    // A random direction and rotation: the fit must not depend on the frame.
    const Vec3 d = Vec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5).normalized();
    const ProjectionFrame frame = makeFrame(d);
    std::vector<Vec3> points;
    for (const Vec3& r : makeRectangle(p, q, 6.3 * unit(rng)).V)
      points.push_back(r.x() * frame.u + r.y() * frame.v + 0.3 * unit(rng) * d + Vec3(1, 2, 3));
    EXPECT_EQ(fitBuildVolume(points, d, {a, b, 1.0}).fits, margin > 0) << p << " " << q << " " << a << " " << b;
    ++checked, fitting += margin > 0;
  }
  EXPECT_GT(checked, 2900);
  EXPECT_GT(fitting, 300);
  EXPECT_LT(fitting, checked - 300);
}

// Random point clouds against a dense sweep of rotations.
TEST(CheckC4, PointCloudsAgreeWithDenseAngleSweep) {
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<Vec3> points(5 + trial * 3);
    const double sx = 0.3 + unit(rng), sy = 0.3 + unit(rng);
    for (Vec3& p : points) p = {sx * gauss(rng), sy * gauss(rng), 0.1 * gauss(rng)};
    const Vec3 volume(2.0 + 3 * unit(rng), 2.0 + 3 * unit(rng), 10.0);
    double best = INFINITY;
    for (int s = 0; s < 20000; ++s) {
      const double angle = M_PI * s / 20000;
      const Vec2 u(std::cos(angle), std::sin(angle)), v(-u.y(), u.x());
      double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
      for (const Vec3& p : points) {
        const Vec2 q(p.x(), p.y());
        u0 = std::min(u0, q.dot(u)), u1 = std::max(u1, q.dot(u)), v0 = std::min(v0, q.dot(v)),
        v1 = std::max(v1, q.dot(v));
      }
      best = std::min(best, std::max((u1 - u0) / volume.x(), (v1 - v0) / volume.y()));
    }
    if (std::abs(best - 1.0) < 2e-3) continue;  // too close to call with the sweep
    EXPECT_EQ(fitBuildVolume(points, Vec3::UnitZ(), volume).fits, best < 1.0) << trial << " " << best;
  }
}

TEST(CheckC4, DegenerateInputs) {
  EXPECT_TRUE(fitBuildVolume({}, Vec3::UnitZ(), {1, 1, 1}).fits);
  EXPECT_TRUE(fitBuildVolume({Vec3(5, 5, 5)}, Vec3::UnitZ(), {1, 1, 1}).fits);
  // A segment of length 1.4 fits a unit square only diagonally (sqrt2 = 1.414).
  EXPECT_TRUE(fitBuildVolume({Vec3(0, 0, 0), Vec3(1.4, 0, 0)}, Vec3::UnitZ(), {1, 1, 1}).fits);
  EXPECT_FALSE(fitBuildVolume({Vec3(0, 0, 0), Vec3(1.42, 0, 0)}, Vec3::UnitZ(), {1, 1, 1}).fits);
}

// ---------------------------------------------------------------- connected

TEST(CheckConnected, TwoPiecesFail) {
  EXPECT_TRUE(checkConnected(test::makeHemisphere()).ok);
  const TriMesh two = merged(test::makeHemisphere(), shifted(test::makeHemisphere(), {3, 0, 0}));
  const CheckItem item = checkConnected(two);
  EXPECT_FALSE(item.ok);
  EXPECT_NE(item.detail.find("2 edge-connected pieces"), std::string::npos) << item.detail;
  // Touching at a single vertex is not edge-connected.
  TriMesh bow;
  bow.V = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  bow.F = {{0, 1, 2}, {0, 3, 4}};
  EXPECT_FALSE(checkConnected(bow).ok);
  EXPECT_FALSE(checkConnected(TriMesh{}).ok);
}

// ---------------------------------------------------------------- Hausdorff

TEST(Hausdorff, SelfIsZeroShiftIsTheShift) {
  const TriMesh box = test::makeBox(1, 1, 1, 4);
  EXPECT_LE(hausdorffDistance(box, box, 20000), 1e-15);  // 0 up to the round-off of the sampled points
  // Shifted along z by s: the centre of the top face is s from the shifted box.
  const double h = hausdorffDistance(box, shifted(box, {0, 0, 0.01}), 20000);
  EXPECT_NEAR(h, 0.01, 1e-12);
  EXPECT_EQ(h, hausdorffDistance(box, shifted(box, {0, 0, 0.01}), 20000));  // deterministic
  // A sphere against its shifted copy: at most the shift, nearly attained.
  const TriMesh sphere = test::makeSphere(24, 48);
  const double hs = hausdorffDistance(sphere, shifted(sphere, {0.02, 0, 0}), 50000);
  EXPECT_LE(hs, 0.02 + 1e-12);
  EXPECT_GT(hs, 0.019);
  EXPECT_TRUE(std::isinf(hausdorffDistance(box, TriMesh{}, 100)));
}

// ---------------------------------------------------------------- whole directories

TEST(CheckDirectory, ValidSphereSplitPasses) {
  const CheckReport r = checkFake("valid", sphereSplit());
  EXPECT_TRUE(r.ok) << r.toTable();
  EXPECT_EQ(r.problems(), 0);
  ASSERT_EQ(r.parts.size(), 2u);
  EXPECT_EQ(r.parts[0].faces, 7 * 64 + 32);
  EXPECT_LE(r.hausdorff, 1e-15);
  EXPECT_NE(itemNamed(r.parts[1].items, "C3").detail.find("32 seam edges"), std::string::npos);
  EXPECT_TRUE(itemNamed(r.parts[0].items, "C4").skipped);
  const std::string table = r.toTable();
  EXPECT_EQ(table.substr(table.size() - 3), "OK\n") << table;
  const nlohmann::json j = r.toJson();
  EXPECT_EQ(j["format"], "parting-check");
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_EQ(j["parts"].size(), 2u);
  EXPECT_EQ(j["parts"][1]["items"].size(), 5u);
  // Without an input path the one recorded in result.json is loaded.
  const auto [input, dir] = writeOutput("valid_no_input", sphereSplit());
  EXPECT_TRUE(checkOutputDirectory("", dir, CheckOptions{1000}).ok);
}

TEST(CheckDirectory, BuildVolumeTooSmallFailsC4) {
  FakeOutput o = sphereSplit();
  o.buildVolume = Vec3(2.01, 2.01, 1.01);
  EXPECT_TRUE(checkFake("volume_ok", o).ok);
  o.buildVolume = Vec3(1.5, 3, 3);
  const CheckReport r = checkFake("volume_small", o);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(itemNamed(r.parts[0].items, "C4").ok);
  EXPECT_FALSE(itemNamed(r.parts[1].items, "C4").ok);
  EXPECT_NE(r.toTable().find("FAILED: 2 problems"), std::string::npos) << r.toTable();
}

TEST(CheckDirectory, InterlockingFailsC3OnlyWithShell) {
  FakeOutput o = sphereSplit();
  o.parts[0].direction = Vec3(0, 0, -1);
  o.parts[1].direction = Vec3(0, 0, 1);
  CheckReport r = checkFake("interlock", o);
  EXPECT_FALSE(itemNamed(r.parts[0].items, "C3").ok);
  EXPECT_FALSE(itemNamed(r.parts[1].items, "C3").ok);  // (C1 fails too: each half leaves into the other)
  o = sphereSplit();
  const auto pair = seamPair();
  o.input.V = {{0, 0, 0}, {0.5, -1, 0}, {1, 0, 0}, {0.5, 1, 0}};  // the pair, welded
  o.input.F = {{0, 1, 2}, {2, 3, 0}};
  o.deformed = o.input;
  o.labels = {0, 1};
  o.parts = {{pair[0], Vec3::UnitZ()}, {pair[1], Vec3(0, -1, 1).normalized()}};
  r = checkFake("interlock_pair", o);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(itemNamed(r.parts[1].items, "C1").ok);
  EXPECT_FALSE(itemNamed(r.parts[1].items, "C3").ok) << r.toTable();
  o.shell = false;
  r = checkFake("interlock_noshell", o);
  EXPECT_TRUE(r.ok) << r.toTable();
  EXPECT_TRUE(itemNamed(r.parts[1].items, "C3").skipped);
}

TEST(CheckDirectory, BadLabelsFail) {
  struct Case {
    const char* name;
    void (*edit)(std::vector<int>&);
  };
  const Case cases[] = {
      {"labels_short", [](std::vector<int>& l) { l.pop_back(); }},
      {"labels_long", [](std::vector<int>& l) { l.push_back(0); }},
      {"labels_unused", [](std::vector<int>& l) { std::fill(l.begin(), l.end(), 0); }},
      {"labels_range", [](std::vector<int>& l) { l[5] = 2; }},
      {"labels_negative", [](std::vector<int>& l) { l[5] = -1; }},
  };
  for (const Case& c : cases) {
    FakeOutput o = sphereSplit();
    c.edit(o.labels);
    const CheckReport r = checkFake(c.name, o);
    EXPECT_FALSE(r.ok) << c.name;
    EXPECT_FALSE(itemNamed(r.global, "labels").ok) << c.name;
    EXPECT_EQ(r.problems(), 1) << c.name << "\n" << r.toTable();
  }
  // Garbage line.
  FakeOutput o = sphereSplit();
  const auto [input, dir] = writeOutput("labels_garbage", o);
  std::ofstream(dir + "/labels.txt", std::ios::app) << "x1\n";
  const CheckReport r = checkOutputDirectory(input, dir, CheckOptions{1000});
  EXPECT_NE(itemNamed(r.global, "labels").detail.find("not an integer"), std::string::npos) << r.toTable();
}

TEST(CheckDirectory, DisconnectedPartFails) {
  FakeOutput o;
  o.input = o.deformed = merged(test::makeHemisphere(), shifted(test::makeHemisphere(), {3, 0, 0}));
  o.labels.assign(o.input.numFaces(), 0);
  o.parts = {{o.input, Vec3::UnitZ()}};
  const CheckReport r = checkFake("disconnected", o);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.problems(), 1) << r.toTable();
  EXPECT_FALSE(itemNamed(r.parts[0].items, "connected").ok);
}

TEST(CheckDirectory, MissingOrBrokenFilesFailCleanly) {
  const auto [input, dir] = writeOutput("missing", sphereSplit());
  fs::remove(dir + "/part_01.obj");
  CheckReport r = checkOutputDirectory(input, dir, CheckOptions{1000});
  EXPECT_FALSE(r.ok);
  const CheckItem& files = itemNamed(r.global, "files");
  EXPECT_FALSE(files.ok);
  EXPECT_NE(files.detail.find("part_01.obj"), std::string::npos) << files.detail;
  EXPECT_TRUE(itemNamed(r.parts[1].items, "C1").skipped);
  EXPECT_NE(r.toTable().find("FAILED"), std::string::npos);

  std::ofstream(dir + "/result.json") << "{ not json";
  r = checkOutputDirectory(input, dir, CheckOptions{1000});
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(itemNamed(r.global, "files").ok);
  EXPECT_TRUE(r.parts.empty());

  r = checkOutputDirectory(input + ".nope", dir + "/nope", CheckOptions{1000});
  EXPECT_FALSE(r.ok);
  EXPECT_NO_THROW(r.toJson().dump());
}

TEST(CheckDirectory, PartFilesMustPartitionTheDeformedMesh) {
  FakeOutput o = sphereSplit();
  o.parts[0].mesh.F.pop_back();  // a face of deformed.obj in no part file
  CheckReport r = checkFake("partition_lacking", o);
  EXPECT_FALSE(itemNamed(r.global, "files").ok);
  EXPECT_NE(itemNamed(r.global, "files").detail.find("in no part file"), std::string::npos) << r.toTable();
  o = sphereSplit();
  o.deformed = shifted(o.deformed, {0, 0, 0.001});  // deformed.obj no longer matches the parts
  r = checkFake("partition_moved", o);
  EXPECT_FALSE(itemNamed(r.global, "files").ok);
  EXPECT_TRUE(itemNamed(r.global, "deviation").ok);
  // The poles move by 0.001 along their (nearly parallel) normals: nearly 0.001.
  EXPECT_NEAR(r.hausdorff * boundingBoxDiagonal(o.input), 0.001, 1e-5);
}

TEST(CheckDirectory, LargeDeviationFails) {
  FakeOutput o = sphereSplit();
  for (FakePart& p : o.parts) p.mesh = shifted(p.mesh, {0, 0, 0.2});
  o.deformed = shifted(o.deformed, {0, 0, 0.2});
  const CheckReport r = checkFake("deviation", o);
  EXPECT_FALSE(itemNamed(r.global, "deviation").ok) << r.toTable();
  EXPECT_EQ(r.problems(), 1) << r.toTable();
  EXPECT_NEAR(r.hausdorff, 0.2 / std::sqrt(12.0), 1e-3);
}

// ---------------------------------------------------------------- a real mesh

// Splits a real mesh into the edge-connected components of {n.z >= 0} and
// {n.z < 0}, each a part along +z or -z: C1 and "connected" hold by construction.
TEST(CheckRealMesh, BimbaUpDownComponents) {
  const auto path = test::sharedMesh("bimba.ply");
  if (!path) GTEST_SKIP() << "bimba.ply not found";
  const LoadedMesh loaded = loadMesh(*path);
  const TriMesh& mesh = loaded.mesh;
  ASSERT_EQ(loaded.inputTriangles, mesh.numFaces()) << "test assumes no dropped faces";
  // Components by flood fill over shared edges within the same side.
  std::map<std::pair<int, int>, std::vector<int>> edgeFaces;
  for (int f = 0; f < mesh.numFaces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F[f][k], b = mesh.F[f][(k + 1) % 3];
      edgeFaces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  std::vector<char> up(mesh.numFaces());
  for (int f = 0; f < mesh.numFaces(); ++f) up[f] = faceAreaVector(mesh, f).z() >= 0;
  std::vector<int> comp(mesh.numFaces(), -1);
  int count = 0;
  for (int seed = 0; seed < mesh.numFaces(); ++seed) {
    if (comp[seed] >= 0) continue;
    std::vector<int> stack = {seed};
    comp[seed] = count;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const int a = mesh.F[f][k], b = mesh.F[f][(k + 1) % 3];
        for (int g : edgeFaces[{std::min(a, b), std::max(a, b)}])
          if (comp[g] < 0 && up[g] == up[f]) comp[g] = count, stack.push_back(g);
      }
    }
    ++count;
  }
  FakeOutput o;
  o.input = o.deformed = mesh;
  o.labels = comp;
  std::vector<std::vector<int>> faces(count);
  for (int f = 0; f < mesh.numFaces(); ++f) faces[comp[f]].push_back(f);
  for (int c = 0; c < count; ++c)
    o.parts.push_back({subMesh(mesh, faces[c]), up[faces[c][0]] ? Vec3::UnitZ() : Vec3(-Vec3::UnitZ())});
  const auto start = std::chrono::steady_clock::now();
  const CheckReport r = checkFake("bimba", o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("bimba: %d faces, %d parts, check %.3f s, %d problems\n", mesh.numFaces(), count, seconds,
              r.problems());
  EXPECT_TRUE(itemNamed(r.global, "files").ok) << r.toTable();
  EXPECT_TRUE(itemNamed(r.global, "labels").ok) << r.toTable();
  EXPECT_LE(r.hausdorff, 1e-15);
  if (std::getenv("PARTING_CHECK_PRINT")) std::printf("%s", r.toTable().c_str());
  for (const PartCheck& p : r.parts) {
    EXPECT_TRUE(itemNamed(p.items, "C1").ok) << p.id;
    EXPECT_TRUE(itemNamed(p.items, "connected").ok) << p.id;
  }
}

}  // namespace
}  // namespace parting
