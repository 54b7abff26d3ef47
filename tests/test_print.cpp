// Support-free printing (core/print.h, Sec 8.5): Eq. 17's sets, Eq. 18's seam
// cost in the solver, the closed print pieces and their support measure, on
// constructed shapes whose answers are known.
#include "core/alpha_expansion.h"
#include "core/mesh_io.h"
#include "core/pipeline.h"
#include "core/print_piece.h"
#include "core/print_check.h"
#include "core/solid_check.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace parting;

namespace {

PrintSettings settings(double angle = 45.0, double tolerance = 1e-6) {
  PrintSettings s;
  s.overhangAngle = angle;
  s.baseTolerance = tolerance;
  return s;
}

// The whole print run on a generated mesh: its prepared mesh and result.
struct PrintRun {
  PreparedMesh prepared;
  PipelineResult result;
};

PrintRun printRun(const TriMesh& mesh, int directions = 100, int restarts = 2) {
  PipelineOptions o;
  o.process = Process::Print;
  o.directions = directions;
  o.restarts = restarts;
  PrintRun run{prepareMesh(loadedFromMemory(mesh, "(generated)")), {}};
  run.result = runPipeline(run.prepared, {}, o);
  runProcessStage(run.prepared, run.result);
  return run;
}

// A cone standing on its base disc, apex up, half-angle given: its sides lean
// inward, its base rests on the plate.
TriMesh makeCone(int segments, double radius, double height) {
  TriMesh m;
  m.V.push_back({0, 0, height});
  m.V.push_back({0, 0, 0});
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * M_PI * i / segments;
    m.V.push_back({radius * std::cos(a), radius * std::sin(a), 0.0});
  }
  for (int i = 0; i < segments; ++i) {
    const int a = 2 + i, b = 2 + (i + 1) % segments;
    m.F.push_back({0, a, b});
    m.F.push_back({1, b, a});
  }
  return m;
}

// Eq. 5 with Eq. 18 on the given sets, without the shell constraint.
SegmentationProblem planarProblem(const TriMesh& m, const MeshTopology& topology,
                                  const std::vector<CandidateSet>& sets, double lambda) {
  SegmentationProblem problem;
  problem.mesh = &m;
  problem.topology = &topology;
  problem.sets = &sets;
  problem.lambda = lambda;
  problem.shell = false;
  problem.seamCost = SeamCost::Planar;
  return problem;
}

// Half a torus (tube of radius r swept at radius R over theta in [0, pi]),
// closed by flat discs at its ends, and its outer half: the faces whose
// normals point away from the torus' axis, a part whose seam (half-circles
// along the tube's top and bottom, joined by the ends' semicircles) bends
// out of every plane.
struct BentTube {
  TriMesh whole, outer;
};

BentTube makeBentTube(int along, int around, double R, double r) {
  BentTube t;
  TriMesh& m = t.whole;
  for (int i = 0; i <= along; ++i)
    for (int j = 0; j < around; ++j) {
      const double theta = 1.5 * M_PI * i / along, psi = 2.0 * M_PI * j / around;
      m.V.push_back({(R + r * std::cos(psi)) * std::cos(theta), (R + r * std::cos(psi)) * std::sin(theta), r * std::sin(psi)});
    }
  const auto at = [&](int i, int j) { return i * around + (j % around); };
  std::vector<char> outer;
  for (int i = 0; i < along; ++i)
    for (int j = 0; j < around; ++j) {
      m.F.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.F.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
      const bool away = std::cos(2.0 * M_PI * (j + 0.5) / around) > 0.0;
      outer.insert(outer.end(), {static_cast<char>(away), static_cast<char>(away)});
    }
  const int start = m.numVertices(), end = start + 1;
  m.V.push_back({R, 0, 0});
  m.V.push_back({0, -R, 0});
  for (int j = 0; j < around; ++j) {
    m.F.push_back({start, at(0, j), at(0, j + 1)});
    m.F.push_back({end, at(along, j + 1), at(along, j)});
    outer.insert(outer.end(), {0, 0});
  }
  std::vector<int> index(m.V.size(), -1);
  for (int f = 0; f < m.numFaces(); ++f) {
    if (!outer[f]) continue;
    Face face = m.F[f];
    for (int& v : face) {
      if (index[v] < 0) index[v] = t.outer.numVertices(), t.outer.V.push_back(m.V[v]);
      v = index[v];
    }
    t.outer.F.push_back(face);
  }
  return t;
}

}  // namespace

TEST(Print, SetsKeepEq17AndThePlate) {
  const TriMesh cube = test::makeBox(1, 1, 1, 2);
  const std::vector<Vec3> normals = faceNormals(cube);
  const std::vector<double> areas = faceAreas(cube);
  // Along +z every face qualifies: the sides are vertical, the bottom rests on the plate.
  const std::vector<CandidateSet> sets = printCandidateSets(cube, normals, areas, {Vec3::UnitZ()}, 45.0, 1e-9);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(static_cast<int>(sets[0].faces.size()), cube.numFaces());
  // Along the diagonal the three faces turned away from it have d.n = -0.577:
  // within 45 degrees of overhang (-0.707), so every face passes Eq. 17, and
  // the set equals the first: duplicates are dropped.
  EXPECT_EQ(printCandidateSets(cube, normals, areas, {Vec3::UnitZ(), Vec3(1, 1, 1).normalized()}, 45.0, 1e-9).size(),
            1u);
  // Lifted off the plate, +z loses the bottom.
  EXPECT_EQ(static_cast<int>(printCandidateSets(cube, normals, areas, {Vec3::UnitZ()}, 45.0, -1.0)[0].faces.size()),
            cube.numFaces() - 8);
  // At 60 degrees (-0.5) they overhang, and none of them is on the plate
  // (the lowest point along the diagonal is a corner).
  const std::vector<CandidateSet> strict =
      printCandidateSets(cube, normals, areas, {Vec3(1, 1, 1).normalized()}, 60.0, 1e-9);
  ASSERT_EQ(strict.size(), 1u);
  for (const int f : strict[0].faces) EXPECT_GE(normals[f].dot(Vec3(1, 1, 1).normalized()), -0.5 - 1e-9);
  EXPECT_EQ(static_cast<int>(strict[0].faces.size()), cube.numFaces() / 2);
  for (const CandidateSet& s : sets)
    for (const uint8_t flag : s.flags) EXPECT_EQ(flag, 0);  // (C2) does not apply: no no-seam flags
}

TEST(Print, PlanarSeamCostIsEq18ScaledByLength) {
  // Two triangles sharing the edge along x; labels along z and along x.
  TriMesh m;
  m.V = {{0, 0, 0}, {2, 0, 0}, {1, 1, 0}, {1, -1, 0}};
  m.F = {{0, 1, 2}, {1, 0, 3}};
  const MeshTopology topology = buildTopology(m);
  std::vector<CandidateSet> sets(2);
  sets[0].direction = Vec3::UnitZ();
  sets[1].direction = Vec3::UnitX();
  for (CandidateSet& s : sets) s.faces = {0, 1}, s.flags = {0, 0};
  SegmentationProblem problem = planarProblem(m, topology, sets, 0.0);
  // |e| = 2, d_0.u = 0, d_1.u = 1: 2 (0.1 + 0 + 1).
  EXPECT_NEAR(evaluateEnergy(problem, {0, 1}).seam, 2.0 * (kPlanarSeamBias + 1.0), 1e-12);
  problem.seamCost = SeamCost::Length;
  EXPECT_NEAR(evaluateEnergy(problem, {0, 1}).seam, 2.0, 1e-12);
}

TEST(Print, SolverLowersEq18EnergyAndTracksItExactly) {
  // On a sphere with many labels the solver's incremental energy must equal
  // Eq. 5 with Eq. 18 evaluated from scratch, and expansions only lower it.
  const TriMesh sphere = test::makeSphere(12, 24);
  const MeshTopology topology = buildTopology(sphere);
  const std::vector<Vec3> normals = faceNormals(sphere);
  const std::vector<double> areas = faceAreas(sphere);
  std::vector<Vec3> dirs;
  for (int i = 0; i < 12; ++i) {
    const double t = std::acos(1.0 - 2.0 * (i + 0.5) / 12), p = 2.4 * i;
    dirs.push_back({std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)});
  }
  const std::vector<CandidateSet> sets = printCandidateSets(sphere, normals, areas, dirs, 45.0, 1e-9);
  const SegmentationProblem problem = planarProblem(sphere, topology, sets, 0.05);
  AlphaExpansionSolver solver(problem);
  solver.initializeRandom(7);
  Energy last = solver.energy();
  for (int i = 0; i < 200; ++i) {
    const ExpansionStep step = solver.step();
    const Energy now = solver.energy();
    EXPECT_FALSE(last < now) << "step " << i << " raised the energy";
    const Energy fresh = evaluateEnergy(problem, solver.labels());
    ASSERT_EQ(fresh.hard, now.hard);
    ASSERT_NEAR(fresh.finite(), now.finite(), 1e-9) << "step " << i;
    last = now;
    if (step.converged) break;
  }
  EXPECT_EQ(last.hard, 0);
}

TEST(Print, CubeIsOnePieceStandingOnThePlate) {
  const PipelineResult r = printRun(test::makeBox(1, 1, 1, 3)).result;
  ASSERT_TRUE(r.print);
  ASSERT_EQ(r.print->pieces.size(), 1u) << "a cube prints in one piece on its base";
  const PrintPiece& p = r.print->pieces[0];
  EXPECT_EQ(p.caps, 0);  // a closed part needs no cap
  EXPECT_TRUE(p.solidCheck.ok()) << p.solidCheck.problem;
  EXPECT_TRUE(p.support.supportFree()) << p.support.supportArea << " area, " << p.support.islands << " islands";
  EXPECT_NEAR(p.support.baseArea, 1.0, 1e-6);
  EXPECT_NEAR(p.solidCheck.volume, 1.0, 1e-5);
}

TEST(Print, SphereSplitsIntoTwoFlatBasedSupportFreePieces) {
  // No direction holds a whole sphere at 45 degrees; two pieces along opposite
  // directions do, with a seam along a circle of latitude (Eq. 18 prices
  // non-horizontal seam edges) that both stand on.
  const TriMesh sphere = test::makeSphere(16, 32);
  const PipelineResult r = printRun(sphere).result;
  ASSERT_TRUE(r.print);
  ASSERT_EQ(r.print->pieces.size(), 2u);
  double volume = 0.0;
  for (const PrintPiece& p : r.print->pieces) {
    EXPECT_TRUE(p.solidCheck.ok()) << p.solidCheck.problem;
    EXPECT_EQ(p.caps, 1);
    EXPECT_LT(p.capFlatness, 1e-9) << "the seam should follow a circle of latitude";
    EXPECT_NE(p.method.find("clipped"), std::string::npos) << "a closed input is clipped at the seams: " << p.problem;
    EXPECT_TRUE(p.support.supportFree()) << p.support.supportArea << " area, " << p.support.islands << " islands";
    EXPECT_GT(p.support.baseArea, 0.1);
    volume += p.solidCheck.volume;
  }
  // The pieces fill the sphere, overlapping only where each is cut 1e-4 of
  // the diagonal beyond the seam: 2 x 1e-4 x diagonal x the equator disc.
  const double overlap = 2.0 * 1e-4 * 2.0 * std::sqrt(3.0) * M_PI;
  EXPECT_NEAR(volume, checkSolid(sphere).volume + overlap, 0.1 * overlap);
  // Eq. 17 on every face of every part along its direction.
  for (int f = 0; f < sphere.numFaces(); ++f) {
    const Vec3& d = r.deformed.parts[r.deformed.facePart[f]].direction;
    EXPECT_GE(d.dot(faceNormal(sphere, f)), -std::cos(M_PI / 4) - 1e-9);
  }
}

TEST(Print, SupportMeasureFindsOverhangsAndIslands) {
  // A cone on its base needs nothing; a second one beside it, apex down and
  // lifted off the plate, starts in mid-air at its apex (an island) though no
  // face of it overhangs 45 degrees.
  const TriMesh cone = makeCone(24, 1.0, 2.0);
  const SupportReport alone = printSupport(cone, Vec3::UnitZ(), settings());
  EXPECT_TRUE(alone.supportFree());
  const double disc = 24 * 0.5 * std::sin(2 * M_PI / 24);
  EXPECT_NEAR(alone.baseArea, disc, 1e-9);
  TriMesh twoCones = cone;
  const int offset = twoCones.numVertices();
  for (const Vec3& v : cone.V) twoCones.V.push_back({v.x() + 3.0, v.y(), 2.5 - v.z()});  // apex at z = 0.5
  for (const Face& t : cone.F) twoCones.F.push_back({t[0] + offset, t[2] + offset, t[1] + offset});  // mirrored
  const SupportReport both = printSupport(twoCones, Vec3::UnitZ(), settings());
  EXPECT_EQ(both.supportFaces, 0);
  EXPECT_EQ(both.islands, 1) << "the hanging apex";
  // A box beside a lower one: its bottom hangs above the plate and overhangs wholly.
  TriMesh boxes = test::makeBox(1, 1, 1, 2);
  const TriMesh high = test::makeBox(1, 1, 1, 2);
  const int first = boxes.numVertices();
  for (const Vec3& v : high.V) boxes.V.push_back(v + Vec3(3.0, 0.0, 0.5));
  for (const Face& t : high.F) boxes.F.push_back({t[0] + first, t[1] + first, t[2] + first});
  const SupportReport hanging = printSupport(boxes, Vec3::UnitZ(), settings());
  EXPECT_NEAR(hanging.supportArea, 1.0, 1e-9);
  EXPECT_NEAR(hanging.baseArea, 1.0, 1e-9);
  EXPECT_EQ(hanging.islands, 0) << "a flat bottom is overhang area, not an island";
}

TEST(Print, CheckRemeasuresTheWrittenPieces) {
  const PrintRun run = printRun(test::makeSphere(12, 24), 60, 1);
  const std::string dir = test::scratchDir("print_check") + "/out";
  writeOutputDirectory(dir, run.prepared, run.result, /*writeInputCopy=*/true);
  const CheckReport report = checkOutputDirectory(dir + "/input.obj", dir);
  EXPECT_TRUE(report.ok) << report.toTable();
  std::set<std::string> names;
  for (const PartCheck& part : report.parts)
    for (const CheckItem& item : part.items) names.insert(item.name);
  EXPECT_TRUE(names.count("support") && names.count("solid"));
}

TEST(Print, BadOptionsAreRefused) {
  PrintOptions o;
  o.overhangAngle = 90.0;
  EXPECT_THROW(validatePrintOptions(o), InputError);
  o.overhangAngle = std::nan("");
  EXPECT_THROW(validatePrintOptions(o), InputError);
  o.overhangAngle = 45.0;
  o.baseTolerance = -1.0;
  EXPECT_THROW(validatePrintOptions(o), InputError);
}

TEST(Print, ACurvedSeamIsClosedByAnInwardCopyOfThePart) {
  // The outer half of a three-quarter torus: its seam projects onto no plane
  // as a simple polygon. Without the whole solid only a fan around the
  // seam's centre closes it, a valid solid far larger than the tube; with
  // the whole, the piece is closed by a copy of the part moved inward (less
  // than half the tube's thickness).
  const BentTube tube = makeBentTube(48, 24, 2.0, 0.6);
  ASSERT_TRUE(checkSolid(tube.whole).ok()) << checkSolid(tube.whole).problem;
  // Make the whole self-intersect (a second, crossing copy far away), so the
  // pieces are capped rather than clipped from it, and only its rays serve.
  TriMesh crossing = tube.whole;
  for (const TriMesh& box : {test::makeBox(1, 1, 1), test::makeBox(1, 1, 1)}) {
    const int base = crossing.numVertices();
    const Vec3 shift = crossing.numVertices() == tube.whole.numVertices() ? Vec3(10, 0, 0) : Vec3(10.5, 0.5, 0.5);
    for (const Vec3& v : box.V) crossing.V.push_back(v + shift);
    for (const Face& f : box.F) crossing.F.push_back({f[0] + base, f[1] + base, f[2] + base});
  }
  const Vec3 up(1, 0, 0);  // radially outward at theta = 0; the part need not print well, only close
  const PrintResult without = printParts({tube.outer}, {up}, settings(), TriMesh{});
  ASSERT_EQ(without.pieces.size(), 1u);
  const double half = 0.5 * checkSolid(tube.whole).volume;
  EXPECT_NE(without.pieces[0].problem.find("fan"), std::string::npos) << without.pieces[0].problem;
  EXPECT_GT(without.pieces[0].solidCheck.volume, 2.0 * half) << "the fan spans the torus' hole";

  const PrintResult with = printParts({tube.outer}, {up}, settings(), crossing);
  ASSERT_EQ(with.pieces.size(), 1u);
  const PrintPiece& p = with.pieces[0];
  EXPECT_TRUE(p.solidCheck.ok()) << p.solidCheck.problem;
  EXPECT_EQ(p.method, "capped");
  EXPECT_NE(p.problem.find("moved inward"), std::string::npos) << p.problem;
  EXPECT_EQ(p.caps, 1);
  // Thinner than half the tube (the outer half, cut at most 40% deep), but solid.
  EXPECT_GT(p.solidCheck.volume, 0.1 * half);
  EXPECT_LT(p.solidCheck.volume, half);
  // The part's surface is all there, but for its corner ears: its faces
  // twice over (the copy), plus those the chords' splits added.
  EXPECT_LE(p.earsRemoved, 4);
  EXPECT_GE(p.solid.numFaces(), 2 * (tube.outer.numFaces() - p.earsRemoved));
}
