// Mold pieces (core/mold.h), the removal analysis (core/removability.h) and
// the solids they rest on (core/height_field_solid.h), on constructed cases
// whose answers are known.
#include "core/height_field_solid.h"
#include "core/mesh_io.h"
#include "core/mold.h"
#include "core/mold_check.h"
#include "core/mold_output.h"
#include "core/mold_vents.h"
#include "core/solid_check.h"
#include "core/solid_query.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>

using namespace parting;

namespace {

// A regular grid patch origin + s*a + t*b, s, t in [0, 1], n x n quads; faces
// counter-clockwise seen from a x b.
TriMesh gridPatch(const Vec3& origin, const Vec3& a, const Vec3& b, int n) {
  TriMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.V.push_back(origin + a * (double(i) / n) + b * (double(j) / n));
  const auto id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.F.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.F.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

double totalVolume(const MoldResult& r) {
  double v = 0.0;
  for (const MoldPiece& p : r.pieces) v += p.solidCheck.volume;
  return v;
}

bool blocks(const RemovabilityResult& r, int piece, int by) {
  for (const Blocking& b : r.blocking)
    if (b.piece == piece && b.by == by) return true;
  return false;
}

// A closed mesh split at z = 0 (by face centroid): the upper faces, the lower ones.
std::vector<TriMesh> splitAtZero(const TriMesh& sphere) {
  std::vector<TriMesh> halves(2);
  for (int h = 0; h < 2; ++h) {
    halves[h].V = sphere.V;
    for (int f = 0; f < sphere.numFaces(); ++f) {
      const double z = (sphere.V[sphere.F[f][0]] + sphere.V[sphere.F[f][1]] + sphere.V[sphere.F[f][2]]).z();
      if ((z > 0) == (h == 0)) halves[h].F.push_back(sphere.F[f]);
    }
  }
  return halves;
}

// The two halves of a sphere, split at the equator.
std::vector<TriMesh> sphereHalves() { return splitAtZero(test::makeSphere(16, 32)); }

}  // namespace

TEST(HeightFieldSolid, MoldBlockOverAHemisphereIsTheCylinderMinusTheDome) {
  const TriMesh dome = test::makeHemisphere(16, 64);
  const double back = 1.5;
  const TriMesh block = moldBlock(dome, back);
  const SolidReport r = checkSolid(block);
  ASSERT_TRUE(r.ok()) << r.problem;
  // Polygon of 64 sides: area 64/2 sin(2pi/64) of the unit circle's pi.
  const double disc = 32.0 * std::sin(2.0 * M_PI / 64.0);
  const double expected = disc * back - 2.0 / 3.0 * M_PI;
  EXPECT_NEAR(r.volume, expected, 0.01 * expected);
  // The back is triangulated on the boundary only: no copies of interior vertices.
  EXPECT_EQ(block.numVertices(), dome.numVertices() + 64);
}

TEST(HeightFieldSolid, VerticalFacesDoNotMakeTheFlatSideDegenerate) {
  // A mesa: a square ring at z = 0 around a plateau at z = 0.5 with vertical
  // sides (d.n = 0 there). Flattening its faces would give zero-area faces.
  TriMesh m;
  const double outer[4][2] = {{0, 0}, {3, 0}, {3, 3}, {0, 3}}, inner[4][2] = {{1, 1}, {2, 1}, {2, 2}, {1, 2}};
  for (const auto& p : outer) m.V.emplace_back(p[0], p[1], 0.0);   // o: 0..3
  for (const auto& p : inner) m.V.emplace_back(p[0], p[1], 0.0);   // b: 4..7
  for (const auto& p : inner) m.V.emplace_back(p[0], p[1], 0.5);   // t: 8..11
  for (int k = 0; k < 4; ++k) {
    const int o0 = k, o1 = (k + 1) % 4, b0 = 4 + k, b1 = 4 + (k + 1) % 4, t0 = 8 + k, t1 = 8 + (k + 1) % 4;
    m.F.push_back({o0, o1, b1});
    m.F.push_back({o0, b1, b0});
    m.F.push_back({b0, b1, t1});  // vertical side, facing away from the plateau
    m.F.push_back({b0, t1, t0});
  }
  m.F.push_back({8, 9, 10});
  m.F.push_back({8, 10, 11});
  const SolidReport stock = checkSolid(millStock(m, -0.5)), mold = checkSolid(moldBlock(m, 1.0));
  EXPECT_TRUE(stock.ok()) << stock.problem;
  EXPECT_TRUE(mold.ok()) << mold.problem;
  EXPECT_NEAR(stock.volume, 9 * 0.5 + 0.5, 1e-9);  // the slab under the ring, and the plateau
  EXPECT_NEAR(mold.volume, 9 * 1.0 - 0.5, 1e-9);
}

TEST(Removability, TwoHemisphericalPiecesComeApart) {
  const std::vector<TriMesh> halves = sphereHalves();
  MoldSettings s = resolveMoldOptions({}, 2.0);
  s.spout = false;
  const MoldResult r = moldParts(halves, {Vec3::UnitZ(), -Vec3::UnitZ()}, s);
  ASSERT_EQ(r.pieces.size(), 2u);
  for (const MoldPiece& p : r.pieces) EXPECT_TRUE(p.solidCheck.ok()) << p.solidCheck.problem;
  EXPECT_TRUE(r.removability.removable);
  EXPECT_EQ(r.removability.order.size(), 2u);
  EXPECT_TRUE(r.removability.blocking.empty()) << r.removability.toJson().dump();
}

TEST(Removability, SwappedDirectionsLockTheHalvesInTheCast) {
  // Each half pulled towards the other: its block sits inside the cast's other half.
  const std::vector<TriMesh> halves = sphereHalves();
  const std::vector<Vec3> pulls = {-Vec3::UnitZ(), Vec3::UnitZ()};
  MoldSettings s = resolveMoldOptions({}, 2.0);
  s.spout = false;
  const MoldResult r = moldParts(halves, pulls, s);
  EXPECT_FALSE(r.removability.removable);
  EXPECT_TRUE(blocks(r.removability, 0, -1)) << "the cast stands in the way of both halves";
  EXPECT_TRUE(blocks(r.removability, 1, -1));
  EXPECT_FALSE(r.removability.explain().empty());
  EXPECT_NE(r.removability.explain()[0].find("the cast"), std::string::npos) << r.removability.explain()[0];
}

TEST(Removability, FacingBlocksInterlockAndAnOrderIsFoundWhenOneExists) {
  // A at x in [0,1] pulled +x runs into B at x in [2,3]; B pulled -x runs into A.
  const TriMesh a = test::makeBox(1, 1, 1);
  TriMesh b = test::makeBox(1, 1, 1);
  for (Vec3& p : b.V) p.x() += 2.0;
  const TriMesh noCast;
  const RemovabilityResult locked = analyzeRemovability({a, b}, {Vec3::UnitX(), -Vec3::UnitX()}, noCast, {});
  EXPECT_FALSE(locked.removable);
  EXPECT_TRUE(blocks(locked, 0, 1));
  EXPECT_TRUE(blocks(locked, 1, 0));
  EXPECT_EQ(locked.stuck.size(), 2u);
  // B pulled up instead: B first, then A.
  const RemovabilityResult ordered = analyzeRemovability({a, b}, {Vec3::UnitX(), Vec3::UnitZ()}, noCast, {});
  EXPECT_TRUE(ordered.removable);
  EXPECT_EQ(ordered.order, (std::vector<int>{1, 0}));
  // Overlapping solids: samples of each lie inside the other.
  TriMesh c = test::makeBox(1, 1, 1);
  for (Vec3& p : c.V) p += Vec3(0.5, 0.25, 0.25);
  const RemovabilityResult overlap = analyzeRemovability({a, c}, {Vec3::UnitZ(), -Vec3::UnitZ()}, noCast, {});
  ASSERT_FALSE(overlap.blocking.empty());
  EXPECT_TRUE(overlap.blocking[0].overlap);
}

TEST(Mold, BlocksThatOverlapAreCarvedApartAndComeOff) {
  // A floor (pulled up) and a wall leaning back at 135 degrees (pulled along
  // its normal): the wall's block reaches over the floor's near the seam.
  // Carving gives that wedge to one piece; both then come off.
  const int n = 8;
  const TriMesh floor = gridPatch(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), n);
  const TriMesh wall = gridPatch(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 1), n);  // faces (1, 0, 1)
  MoldOptions o;
  o.wall = 0.25;
  o.spout = false;
  const std::vector<Vec3> pulls = {Vec3::UnitZ(), Vec3(1, 0, 1).normalized()};
  const MoldResult r = moldParts({floor, wall}, pulls, resolveMoldOptions(o, 1.0));
  for (const MoldPiece& p : r.pieces) EXPECT_TRUE(p.solidCheck.ok()) << p.solidCheck.problem;
  EXPECT_TRUE(r.complete()) << r.pieces[0].cavityCoverage << " " << r.pieces[1].cavityCoverage;
  EXPECT_TRUE(r.removability.removable) << r.removability.toJson().dump();
  // Uncarved, the blocks (0.25 deep over areas 1 and sqrt 2) overlap by the wedge at the seam.
  const double blocks = 0.25 * (1.0 + std::sqrt(2.0));
  EXPECT_LT(totalVolume(r), blocks - 0.01);
  EXPECT_GT(totalVolume(r), blocks - 0.25 * 0.25);
  // The raw blocks, analysed as they are, do not come apart: they overlap.
  std::vector<TriMesh> raw;
  for (int i = 0; i < 2; ++i) {
    const FabricationFrame f = fabricationFrame(i == 0 ? floor : wall, pulls[i]);
    TriMesh b = moldBlock(toFrame(i == 0 ? floor : wall, f), f.extent.z() + 0.25);
    for (Vec3& p : b.V) p = f.toInput(p);
    raw.push_back(b);
  }
  const RemovabilityResult rawResult = moldRemovability(raw, {floor, wall}, pulls, {});
  EXPECT_FALSE(rawResult.removable);
}

TEST(Mold, AClearanceKeepsThePiecesApartByAtLeastIt) {
  // The floor and the leaning wall again, with --clearance 0.03: the piece
  // carved second keeps that gap from the first everywhere (its vertices
  // are sampled), both stay valid solids, the mold still comes apart, and it
  // is a real gap: without it the pieces touch.
  const int n = 8;
  const TriMesh floor = gridPatch(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), n);
  const TriMesh wall = gridPatch(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 1), n);
  const std::vector<Vec3> pulls = {Vec3::UnitZ(), Vec3(1, 0, 1).normalized()};
  // Vertices of either piece to the other's surface, independently of the
  // mold's own measurement.
  const auto gap = [&](const MoldResult& r) {
    double least = 1e300;
    for (int from = 0; from < 2; ++from) {
      const SolidQuery other(r.pieces[1 - from].solid);
      for (const Vec3& p : r.pieces[from].solid.V) least = std::min(least, other.distance(p));
    }
    return least;
  };
  MoldOptions o;
  o.wall = 0.25;
  o.spout = false;
  o.keys = false;
  const MoldResult tight = moldParts({floor, wall}, pulls, resolveMoldOptions(o, 1.0));
  o.clearance = 0.03;
  const MoldResult r = moldParts({floor, wall}, pulls, resolveMoldOptions(o, 1.0));
  for (const MoldPiece& p : r.pieces) {
    EXPECT_TRUE(p.solidCheck.ok()) << p.solidCheck.problem;
    EXPECT_TRUE(p.clearanceProblem.empty()) << p.clearanceProblem;
  }
  EXPECT_TRUE(r.removability.removable) << r.removability.toJson().dump();
  std::printf("gap between the pieces: %.3g without, %.3g with --clearance 0.03; cavity coverage %.3f, %.3f\n",
              gap(tight), gap(r), r.pieces[0].cavityCoverage, r.pieces[1].cavityCoverage);
  EXPECT_LT(gap(tight), 0.3 * 0.03);
  EXPECT_GE(gap(r), 0.03 * 0.99);
  const MoldPiece& later = r.pieces[r.pieces[0].carveRank == 0 ? 1 : 0];
  EXPECT_DOUBLE_EQ(later.clearance, 0.03);
  EXPECT_NEAR(later.gap, gap(r), 1e-12) << "the mold measures the same gap";
  // The gap takes the strip of the second cavity that lies within it of the
  // first piece's path, no more: here the wall leans away from the floor's.
  for (const MoldPiece& p : r.pieces) EXPECT_GT(p.cavityCoverage, 0.9);
  EXPECT_LT(totalVolume(r), totalVolume(tight));
}

TEST(Mold, WithASeamDroppingAlongItTheMeasuredGapAndTheReportAgree) {
  // The floor and wall again, but the wall (carved first, the larger) pulled
  // along a direction leaning along the seam (60 degrees from its normal;
  // still a height field), so the seam drops steeply in its frame. The sweep
  // keeps the clearance across its walls and below the surface, not
  // necessarily along such a seam; whatever the geometry gives (here the full
  // clearance), the measured gap and the report agree.
  const int n = 8;
  const TriMesh floor = gridPatch(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), n);
  const TriMesh wall = gridPatch(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 1), n);
  MoldOptions o;
  o.wall = 0.25;
  o.spout = false;
  o.keys = false;
  o.clearance = 0.03;
  const std::vector<Vec3> pulls = {Vec3::UnitZ(),
                                   (Vec3(1, 0, 1).normalized() + Vec3(0, std::sqrt(3.0), 0)).normalized()};
  const MoldResult r = moldParts({floor, wall}, pulls, resolveMoldOptions(o, 1.0));
  int measured = 0;
  for (const MoldPiece& p : r.pieces) {
    EXPECT_TRUE(p.solidCheck.ok()) << p.solidCheck.problem;
    if (p.gap < 0.0) continue;
    ++measured;
    EXPECT_EQ(p.gap < 0.99 * 0.03, !p.clearanceProblem.empty()) << p.gap << ": " << p.clearanceProblem;
    std::printf("leaning pull: gap %.4g (clearance 0.03)%s%s\n", p.gap, p.clearanceProblem.empty() ? "" : ": ",
                p.clearanceProblem.c_str());
  }
  EXPECT_EQ(measured, 1) << "the piece carved second has a gap to the first";
}

TEST(Mold, KeysSitOnTheContactFaceAndThePiecesStillComeOff) {
  // The floor and the leaning wall of the test above share a carved contact
  // face. A key's ball sits on it, on the piece carved first (it comes off
  // first), in a groove of the other; both stay valid, complete solids, the
  // mold still comes apart, and `parting check` finds every key in the files.
  const int n = 8;
  const TriMesh floor = gridPatch(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), n);
  const TriMesh wall = gridPatch(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 1), n);
  const std::vector<Vec3> pulls = {Vec3::UnitZ(), Vec3(1, 0, 1).normalized()};
  MoldOptions o;
  o.wall = 0.25;
  o.spout = false;
  o.keys = false;
  const MoldResult plain = moldParts({floor, wall}, pulls, resolveMoldOptions(o, 1.0));
  EXPECT_TRUE(plain.keys.empty());
  o.keys = true;
  o.keyRadius = 0.04;
  const MoldResult r = moldParts({floor, wall}, pulls, resolveMoldOptions(o, 1.0));
  ASSERT_FALSE(r.keys.empty()) << r.keysProblem << ", left out " << r.keysLeftOut;
  EXPECT_LE(r.keys.size(), 2u) << "two keys per pair at most";
  for (const MoldPiece& p : r.pieces) EXPECT_TRUE(p.solidCheck.ok()) << p.solidCheck.problem;
  EXPECT_TRUE(r.complete());
  EXPECT_TRUE(r.removability.removable) << r.removability.toJson().dump();
  const double ball = 4.0 / 3.0 * M_PI * std::pow(0.04, 3);
  for (const MoldKey& k : r.keys) {
    EXPECT_LT(r.pieces[k.bump].carveRank, r.pieces[k.socket].carveRank) << "the bump rides on the piece pulled first";
    EXPECT_NEAR(k.radius, 0.04, 1e-12);
    // Above the floor's plane and in front of the wall's (the cast lies in both).
    EXPECT_GE(k.at.z(), 1.5 * 0.04 - 1e-9);
    EXPECT_GE((k.at.x() + k.at.z()) / std::sqrt(2.0), 1.5 * 0.04 - 1e-9);
  }
  // The bump piece gains about half a ball per key, the socket piece loses at least that.
  const int bump = r.keys[0].bump, socket = r.keys[0].socket;
  const double gained = r.pieces[bump].solidCheck.volume - plain.pieces[bump].solidCheck.volume;
  const double lost = plain.pieces[socket].solidCheck.volume - r.pieces[socket].solidCheck.volume;
  EXPECT_GT(gained, 0.3 * ball * r.keys.size());
  EXPECT_LT(gained, 0.7 * ball * r.keys.size());
  EXPECT_GT(lost, 0.4 * ball * r.keys.size());

  // The check re-finds the keys in the written files, and notices a wrong claim.
  const std::string dir = test::scratchDir("mold_keys");
  nlohmann::json summary;
  const std::vector<nlohmann::json> entries = writeMoldFiles(dir, r, "model", &summary);
  nlohmann::json result = {{"parts", nlohmann::json::array()}, {"mold", summary}};
  for (const nlohmann::json& e : entries) result["parts"].push_back({{"mold", e}});
  std::vector<TriMesh> pieces;
  ASSERT_EQ(readMoldPieces(result, dir, &pieces), "");
  const CheckItem found = checkMoldKeys(result, pieces);
  EXPECT_TRUE(found.ok) << found.detail;
  result["mold"]["keys"]["made"][0]["at"] = {0.5, 0.5, 2.0};  // in the air above both pieces
  const CheckItem wrong = checkMoldKeys(result, pieces);
  EXPECT_FALSE(wrong.ok) << wrong.detail;
  result["mold"]["keys"]["made"][0]["at"] = {0.5, "x"};  // malformed: a failed item, not a crash
  EXPECT_FALSE(checkMoldKeys(result, pieces).ok);
  result["mold"]["keys"]["made"][0] = "key";
  EXPECT_FALSE(checkMoldKeys(result, pieces).ok);
}

TEST(Mold, AnInsideCornerIsReportedIncomplete) {
  // A floor (pulled up) and a wall (pulled along +x) meeting at an inside
  // corner: the wall's block lies wholly in the floor's path and the floor's
  // in the wall's, so whichever piece is carved second loses its cavity. The
  // mold must say so, not pass it off as complete.
  const int n = 8;
  const TriMesh floor = gridPatch(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), n);
  const TriMesh wall = gridPatch(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), n);
  MoldOptions o;
  o.wall = 0.25;
  o.spout = false;
  const MoldResult r = moldParts({floor, wall}, {Vec3::UnitZ(), Vec3::UnitX()}, resolveMoldOptions(o, 1.0));
  EXPECT_FALSE(r.complete());
  const double worst = std::min(r.pieces[0].cavityCoverage, r.pieces[1].cavityCoverage);
  EXPECT_LT(worst, kMinCavityCoverage);
}

TEST(Mold, SpoutOpensTheHighestPieceAtTheTop) {
  const std::vector<TriMesh> halves = sphereHalves();
  MoldSettings with = resolveMoldOptions({}, 2.0);
  MoldSettings without = with;
  without.spout = false;
  const MoldResult a = moldParts(halves, {Vec3::UnitZ(), -Vec3::UnitZ()}, with);
  const MoldResult b = moldParts(halves, {Vec3::UnitZ(), -Vec3::UnitZ()}, without);
  ASSERT_TRUE(a.pieces[0].spout) << a.pieces[0].spoutProblem;
  EXPECT_FALSE(a.pieces[1].spout);
  EXPECT_TRUE(a.pieces[0].solidCheck.ok()) << a.pieces[0].solidCheck.problem;
  EXPECT_NEAR(a.pieces[0].spoutAt.z(), 1.0, 1e-9);
  // The hole takes about pi r^2 (wall + the dome's top) out of the piece.
  const double r = with.spoutRadius, lost = b.pieces[0].solidCheck.volume - a.pieces[0].solidCheck.volume;
  EXPECT_GT(lost, 0.8 * M_PI * r * r * with.wall);
  EXPECT_TRUE(a.removability.removable);
}

// A sphere with two horns of different height on its top half: poured with
// +z up, the taller horn's tip is the spout's place, and air is trapped in
// the other horn (its tip lies 0.26 above the saddle between them).
std::vector<TriMesh> hornedHalves() {
  TriMesh sphere = test::makeSphere(24, 48);
  for (Vec3& v : sphere.V) {
    if (v.z() <= 0) continue;
    const auto horn = [&](double x, double height) {
      return height * std::exp(-((v.x() - x) * (v.x() - x) + v.y() * v.y()) / 0.05);
    };
    v.z() *= 1.0 + horn(0.5, 0.6) + horn(-0.5, 0.45);
  }
  return splitAtZero(sphere);
}

TEST(Mold, AirPocketsAreTheHornTipsAndTheLowerOneGetsAVent) {
  const std::vector<TriMesh> halves = hornedHalves();
  const std::vector<AirPocket> pockets = airPockets(halves, Vec3::UnitZ(), 0.01);
  ASSERT_EQ(pockets.size(), 2u) << "the two horn tips, nothing on the smooth rest";
  EXPECT_NEAR(pockets[0].at.x(), 0.5, 0.1);
  EXPECT_NEAR(pockets[1].at.x(), -0.5, 0.1);
  EXPECT_EQ(pockets[1].parts, std::vector<int>{0});
  // Poured the other way up, the bottom pole is the only pocket.
  EXPECT_EQ(airPockets(halves, -Vec3::UnitZ(), 0.01).size(), 1u);

  const MoldResult r = moldParts(halves, {Vec3::UnitZ(), -Vec3::UnitZ()}, resolveMoldOptions({}, 2.0));
  ASSERT_TRUE(r.pieces[0].spout) << r.pieces[0].spoutProblem;
  EXPECT_NEAR(r.pieces[0].spoutAt.x(), 0.5, 0.1) << "the spout at the taller horn";
  ASSERT_EQ(r.pieces[0].vents.size(), 1u);
  EXPECT_NEAR(r.pieces[0].vents[0].x(), -0.5, 0.1) << "the vent at the other";
  EXPECT_TRUE(r.pieces[1].vents.empty());
  EXPECT_TRUE(r.unvented.empty());
  for (const MoldPiece& p : r.pieces) EXPECT_TRUE(p.solidCheck.ok()) << p.solidCheck.problem;
  EXPECT_TRUE(r.removability.removable);
  // The vent is a hole: along the piece's direction above the pocket, the piece has no material.
  MoldOptions noVents;
  noVents.vents = false;
  const MoldResult plain = moldParts(halves, {Vec3::UnitZ(), -Vec3::UnitZ()}, resolveMoldOptions(noVents, 2.0));
  const double hole = M_PI * std::pow(r.settings.ventRadius, 2) * r.settings.wall;
  EXPECT_GT(plain.pieces[0].solidCheck.volume - r.pieces[0].solidCheck.volume, 0.8 * hole);
  // The check finds the hole in the written piece, and not in the unvented one.
  const std::string dir = test::scratchDir("mold_vents");
  for (const auto* mold : {&r, &plain}) {
    nlohmann::json summary;
    const std::vector<nlohmann::json> entries = writeMoldFiles(dir, *mold, "model", &summary);
    nlohmann::json result = {{"parts", nlohmann::json::array()}, {"mold", summary}};
    for (const nlohmann::json& e : entries) result["parts"].push_back({{"mold", e}});
    result["parts"][0]["mold"]["vents"] = {{r.pieces[0].vents[0].x(), r.pieces[0].vents[0].y(), r.pieces[0].vents[0].z()}};
    std::vector<TriMesh> pieces;
    ASSERT_EQ(readMoldPieces(result, dir, &pieces), "");
    const CheckItem item = checkMoldVents(result, pieces);
    EXPECT_EQ(item.ok, mold == &r) << item.detail;
  }

  // A pocket whose only piece is pulled (nearly) sideways cannot be vented: the mold says so.
  const Vec3 sideways = Vec3(1, 0, 0.2).normalized();
  const MoldResult side = moldParts(halves, {sideways, -Vec3::UnitZ()}, resolveMoldOptions({}, 2.0));
  ASSERT_FALSE(side.unvented.empty());
  EXPECT_NE(side.unvented[0].why.find("opens upwards"), std::string::npos) << side.unvented[0].why;
}

TEST(Mold, RejectsAbsurdParameters) {
  MoldOptions o;
  o.wall = -1.0;
  EXPECT_THROW(validateMoldOptions(o), InputError);
  o = {};
  o.pourDirection = Vec3::Zero();
  EXPECT_THROW(validateMoldOptions(o), InputError);
  o = {};
  o.spoutRadius = std::nan("");
  EXPECT_THROW(validateMoldOptions(o), InputError);
  o = {};
  o.keyRadius = 0.0;
  EXPECT_THROW(validateMoldOptions(o), InputError);
  o = {};
  o.ventRadius = -0.1;
  EXPECT_THROW(validateMoldOptions(o), InputError);
  o = {};
  o.clearance = std::numeric_limits<double>::infinity();
  EXPECT_THROW(validateMoldOptions(o), InputError);
  EXPECT_NO_THROW(validateMoldOptions(MoldOptions{}));
}

TEST(Mold, TheSameInputGivesTheSameSolidsWhateverTheHeapLooksLike) {
  // CGAL's corefinement orders the vertices it creates by the heap addresses
  // of its boxes. Blocks of memory held during each run move those
  // addresses; the written pieces must not change with them.
  const TriMesh floor = gridPatch(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), 8);
  const TriMesh wall = gridPatch(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 1), 8);
  MoldOptions o;
  o.wall = 0.25;
  const std::vector<Vec3> pulls = {Vec3::UnitZ(), Vec3(1, 0, 1).normalized()};
  std::vector<TriMesh> first;
  for (int run = 0; run < 4; ++run) {
    std::vector<std::unique_ptr<char[]>> held;
    for (int k = 0; k < 97 * run; ++k) held.emplace_back(new char[16 + 40 * (k % 7)]);
    const MoldResult r = moldParts({floor, wall}, pulls, resolveMoldOptions(o, 1.0));
    ASSERT_EQ(r.pieces.size(), 2u);
    if (run == 0) {
      for (const MoldPiece& p : r.pieces) first.push_back(p.solid);
      continue;
    }
    for (size_t i = 0; i < first.size(); ++i) {
      EXPECT_EQ(r.pieces[i].solid.V, first[i].V) << "run " << run << ", piece " << i;
      EXPECT_EQ(r.pieces[i].solid.F, first[i].F) << "run " << run << ", piece " << i;
    }
  }
}
