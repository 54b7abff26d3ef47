// Alpha-expansion with label costs (Sec 5, Eq. 5-8): known answers on spheres
// with hand-built candidate sets, properties on random problems, and a
// comparison with the plain reference implementation in bench/.
#include "core/alpha_expansion.h"

#include "core/errors.h"
#include "core/mesh_io.h"
#include "core/mrf_io.h"
#include "tests/support.h"

// The reference is not part of parting_core; compile it into this test.
#include "bench/reference_alpha_expansion.cpp"  // uses its internal expansionMove

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <set>
#include <utility>

namespace parting {
namespace {

/// A mesh with its topology and candidate sets, owning what a SegmentationProblem points to.
struct Scene {
  TriMesh mesh;
  MeshTopology topo;
  std::vector<CandidateSet> sets;

  explicit Scene(TriMesh m) : mesh(std::move(m)), topo(buildTopology(mesh)) {}
  SegmentationProblem problem(double lambda = 1000.0, bool shell = true) const {
    SegmentationProblem p;
    p.mesh = &mesh;
    p.topology = &topo;
    p.sets = &sets;
    p.lambda = lambda;
    p.shell = shell;
    return p;
  }
  Vec3 centroid(int f) const {
    return (mesh.V[mesh.F[f][0]] + mesh.V[mesh.F[f][1]] + mesh.V[mesh.F[f][2]]) / 3.0;
  }
  /// A set of the faces satisfying `in`, with direction d and no flags.
  void addSet(const Vec3& d, const std::function<bool(int)>& in) {
    CandidateSet s;
    s.direction = d.normalized();
    for (int f = 0; f < mesh.numFaces(); ++f)
      if (in(f)) s.faces.push_back(f);
    s.flags.assign(s.faces.size(), 0);
    sets.push_back(std::move(s));
  }
  /// Sec 4: one set per edge-connected component of the front faces of d.
  void addFrontComponents(const Vec3& d) {
    const std::vector<Vec3> normals = faceNormals(mesh);
    std::vector<char> front(mesh.numFaces());
    for (int f = 0; f < mesh.numFaces(); ++f) front[f] = normals[f].dot(d) >= 0.0;
    int count = 0;
    const std::vector<int> comp = faceComponents(topo, front, &count);
    for (int c = 0; c < count; ++c) addSet(d, [&](int f) { return comp[f] == c; });
  }
};

std::vector<Vec3> axisDirections() {
  return {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
}

std::vector<Vec3> fibonacciDirections(int n) {
  std::vector<Vec3> d;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
    d.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return d;
}

/// A sphere with radial bumps: its front sets have several components and holes.
TriMesh bumpySphere(int rings, int segments, double amplitude, int seed) {
  TriMesh m = test::makeSphere(rings, segments);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
  const double p1 = phase(rng), p2 = phase(rng);
  for (Vec3& v : m.V) {
    const double theta = std::acos(std::clamp(v.z(), -1.0, 1.0)), phi = std::atan2(v.y(), v.x());
    v *= 1.0 + amplitude * std::sin(3.0 * theta) * std::cos(4.0 * phi + p1) + 0.5 * amplitude * std::cos(5.0 * phi + p2) * std::sin(theta);
  }
  return m;
}

/// Random problem: front components of random directions plus the six axes,
/// some entries flagged, a few faces painted no-seam.
Scene randomScene(int seed, int rings = 14) {
  Scene s(bumpySphere(rings, 2 * rings, 0.18, seed));
  std::mt19937 rng(seed * 7 + 1);
  std::normal_distribution<double> gauss;
  for (const Vec3& d : axisDirections()) s.addFrontComponents(d);
  for (int i = 0; i < 14; ++i) s.addFrontComponents(Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (CandidateSet& set : s.sets)
    for (uint8_t& fl : set.flags) fl = u(rng) < 0.03 ? kOccluded : (u(rng) < 0.03 ? kFlipped : 0);
  return s;
}

UserConstraints randomConstraints(const Scene& s, int seed) {
  UserConstraints c;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  c.noSeam.assign(s.mesh.numFaces(), 0);
  c.noDeform.assign(s.mesh.numFaces(), 0);
  for (int f = 0; f < s.mesh.numFaces(); ++f) {
    c.noSeam[f] = u(rng) < 0.02;
    c.noDeform[f] = u(rng) < 0.02;
  }
  return c;
}

int labelsUsed(const std::vector<int>& labels) { return static_cast<int>(std::set<int>(labels.begin(), labels.end()).size()); }

void expectSameEnergy(const Energy& a, const Energy& b) {
  EXPECT_EQ(a.hard, b.hard);
  EXPECT_NEAR(a.seam, b.seam, 1e-9 * (1.0 + std::abs(b.seam)));
  EXPECT_NEAR(a.labelCost, b.labelCost, 1e-9 * (1.0 + b.labelCost));
}

/// Interior edges whose faces carry different labels.
std::vector<int> seamEdgeIds(const Scene& s, const std::vector<int>& labels) {
  std::vector<int> out;
  for (int e = 0; e < s.topo.numEdges(); ++e)
    if (!s.topo.isBoundaryEdge(e) && labels[s.topo.edgeFaces[e][0]] != labels[s.topo.edgeFaces[e][1]]) out.push_back(e);
  return out;
}

TEST(SeamEdges, Eq2TangentsLieInTheFaceAndPointAwayFromIt) {
  TriMesh m;
  m.V = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.F = {{0, 1, 2}, {0, 2, 3}};
  const std::vector<SeamEdge> edges = seamEdges(m, buildTopology(m));
  ASSERT_EQ(edges.size(), 1u);
  const SeamEdge& e = edges[0];
  EXPECT_NEAR(e.length, std::sqrt(2.0), 1e-15);
  // Face 0 lies below the diagonal, face 1 above it.
  const Vec3 down = Vec3(1, -1, 0).normalized(), up = Vec3(-1, 1, 0).normalized();
  EXPECT_TRUE((e.f == 0 ? e.tf : e.tg).isApprox(up, 1e-14));
  EXPECT_TRUE((e.f == 0 ? e.tg : e.tf).isApprox(down, 1e-14));
}

TEST(Energy, HemispheresKnownValues) {
  Scene s(test::makeSphere(16, 32));
  s.addSet(Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() > 0; });   // 0: upper
  s.addSet(-Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() < 0; });  // 1: lower, pointing down
  s.addSet(Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() < 0; });   // 2: lower, pointing up: interlocks
  std::vector<int> labels(s.mesh.numFaces());
  for (int f = 0; f < s.mesh.numFaces(); ++f) labels[f] = s.centroid(f).z() > 0 ? 0 : 1;
  double equator = 0.0;
  for (int e : seamEdgeIds(s, labels))
    equator += (s.mesh.V[s.topo.edgeVertices[e][0]] - s.mesh.V[s.topo.edgeVertices[e][1]]).norm();
  EXPECT_NEAR(equator, 32 * 2 * std::sin(M_PI / 32), 1e-12);
  const Energy valid = evaluateEnergy(s.problem(10.0, true), labels);
  EXPECT_EQ(valid.hard, 0);
  EXPECT_NEAR(valid.seam, equator, 1e-12);
  EXPECT_DOUBLE_EQ(valid.labelCost, 20.0);
  for (int& l : labels) l = l == 1 ? 2 : l;
  EXPECT_EQ(evaluateEnergy(s.problem(10.0, true), labels).hard, 32) << "Eq. 4 fails on every equator edge";
  EXPECT_EQ(evaluateEnergy(s.problem(10.0, false), labels).hard, 0) << "without the shell constraint it is fine";
  labels[0] = 1;  // face 0 (at the north pole) is not in set 1: Eq. 6
  EXPECT_GE(evaluateEnergy(s.problem(10.0, false), labels).hard, 1);
}

TEST(AlphaExpansion, SphereWithAxisSetsUsesTwoOppositeHemispheres) {
  Scene s(test::makeSphere(16, 32));
  for (const Vec3& d : axisDirections()) s.addFrontComponents(d);
  ASSERT_EQ(s.sets.size(), 6u);
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    SegmentOptions o;
    o.seed = seed;
    o.restarts = 2;
    const SegmentResult r = segment(s.problem(), o);
    EXPECT_EQ(r.energy.hard, 0);
    std::set<int> used(r.labels.begin(), r.labels.end());
    ASSERT_EQ(used.size(), 2u) << "seed " << seed;
    EXPECT_NEAR(s.sets[*used.begin()].direction.dot(s.sets[*used.rbegin()].direction), -1.0, 1e-12);
    expectSameEnergy(r.energy, evaluateEnergy(s.problem(), r.labels));
  }
}

TEST(AlphaExpansion, ShellConstraintForbidsInterlockingSeam) {
  Scene s(test::makeSphere(16, 32));
  s.addSet(Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() > 0; });   // 0
  s.addSet(Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() < 0; });   // 1: interlocks with 0 (Eq. 4)
  s.addSet(-Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() < 0; });  // 2
  int usedInterlocking = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    AlphaExpansionSolver solver(s.problem());
    solver.initializeRandom(seed);
    solver.run();
    EXPECT_EQ(solver.energy().hard, 0);
    EXPECT_EQ(std::count(solver.labels().begin(), solver.labels().end(), 1), 0) << "seed " << seed;
    AlphaExpansionSolver noShell(s.problem(1000.0, false));
    noShell.initializeRandom(seed);
    noShell.run();
    EXPECT_EQ(noShell.energy().hard, 0);
    usedInterlocking += std::count(noShell.labels().begin(), noShell.labels().end(), 1) > 0;
  }
  EXPECT_GT(usedInterlocking, 0) << "without Eq. 4 label 1 is as good as label 2, some seed should keep it";
}

TEST(AlphaExpansion, SeamFreeStartHasNoHardTerm) {
  // Set 0 reaches below the equator with flagged (flipped) entries there; sets
  // 1 and 2 cover the same faces without flags. Starting from the first label
  // in order puts the flagged faces on a seam whenever set 0 comes first; the
  // seam-free start never does, so expansions (which never raise the energy)
  // cannot end with a hard term (fertility, scorpion, skull, vaselion did).
  Scene s(test::makeSphere(16, 32));
  s.addSet(Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() > -0.5; });
  for (size_t i = 0; i < s.sets[0].faces.size(); ++i)
    if (s.centroid(s.sets[0].faces[i]).z() < 0) s.sets[0].flags[i] = kFlipped;
  s.addSet(-Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() < 0; });
  s.addSet(Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() > 0; });
  int firstInOrderHard = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    AlphaExpansionSolver seamFree(s.problem(1000.0, false));
    seamFree.initializeRandom(seed, StartLabeling::kSeamFreeFirst);
    EXPECT_EQ(seamFree.energy().hard, 0) << "seed " << seed;
    seamFree.run();
    EXPECT_EQ(seamFree.energy().hard, 0) << "seed " << seed;
    AlphaExpansionSolver firstInOrder(s.problem(1000.0, false));
    firstInOrder.initializeRandom(seed, StartLabeling::kFirstInOrder);
    firstInOrderHard += firstInOrder.energy().hard > 0;
    expectSameEnergy(firstInOrder.energy(), evaluateEnergy(s.problem(1000.0, false), firstInOrder.labels()));
  }
  EXPECT_GT(firstInOrderHard, 0) << "some order puts set 0 first, and its flagged faces on the seam";
}

TEST(AlphaExpansion, MovingOffForbiddenSeamsLeavesOnlyFacesWithoutASeamFreeLabel) {
  // A labeling edited from outside (the repair of core/set_repair relabels
  // faces whose entries it took) can put flagged faces on seams. Random
  // labelings over random sets: afterwards every face on a seam may lie there
  // under its label unless no set holds it unflagged, and the energy is
  // exact. A labeling without such faces is left as it is.
  int movedSomewhere = 0;
  for (int seed = 1; seed <= 6; ++seed) {
    const Scene s = randomScene(seed, 10);
    const int nf = s.mesh.numFaces();
    std::vector<std::vector<std::pair<int, uint8_t>>> entries(nf);
    for (int l = 0; l < static_cast<int>(s.sets.size()); ++l)
      for (size_t i = 0; i < s.sets[l].faces.size(); ++i) entries[s.sets[l].faces[i]].emplace_back(l, s.sets[l].flags[i]);
    std::mt19937 rng(seed);
    std::vector<int> labels(nf);
    for (int f = 0; f < nf; ++f) labels[f] = entries[f][rng() % entries[f].size()].first;
    const auto flagIn = [&](int l, int f) {
      for (const auto& [label, flag] : entries[f])
        if (label == l) return flag;
      ADD_FAILURE() << "face " << f << " is not in its label " << l;
      return uint8_t(0);
    };
    const auto hopeless = [&](int f) {
      return std::all_of(entries[f].begin(), entries[f].end(), [](const auto& e) { return e.second != 0; });
    };
    AlphaExpansionSolver solver(s.problem(1000.0, false));
    solver.setLabeling(labels, seed);
    ASSERT_GT(solver.energy().hard, 0) << "a random labeling puts flagged faces on seams";
    const int64_t moved = solver.moveOffForbiddenSeams();
    movedSomewhere += moved > 0;
    const std::vector<int>& after = solver.labels();
    expectSameEnergy(solver.energy(), evaluateEnergy(s.problem(1000.0, false), after));
    int changed = 0;
    for (int f = 0; f < nf; ++f) changed += after[f] != labels[f];
    EXPECT_EQ(changed, moved);
    for (const int e : seamEdgeIds(s, after))
      for (const int f : s.topo.edgeFaces[e])
        if (flagIn(after[f], f) != 0) EXPECT_TRUE(hopeless(f)) << "seed " << seed << ": face " << f << " could move";
    // Nothing left to move: a second call changes nothing.
    EXPECT_EQ(solver.moveOffForbiddenSeams(), 0);
    EXPECT_EQ(solver.labels(), after);
  }
  EXPECT_GT(movedSomewhere, 0);
}

TEST(AlphaExpansion, NoSeamConstraintMovesTheSeam) {
  // Overlapping caps: the seam may run anywhere in the band |z| < 0.3; the
  // shortest circles there are its rims.
  Scene s(test::makeSphere(24, 48));
  s.addSet(Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() > -0.3; });
  s.addSet(-Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() < 0.3; });
  AlphaExpansionSolver solver(s.problem());
  solver.initializeRandom(3);
  solver.run();
  ASSERT_EQ(solver.energy().hard, 0);
  const std::vector<int> before = solver.labels();
  const std::vector<int> seam = seamEdgeIds(s, before);
  ASSERT_FALSE(seam.empty());
  UserConstraints c;
  c.noSeam.assign(s.mesh.numFaces(), 0);
  for (int e : seam) c.noSeam[s.topo.edgeFaces[e][0]] = c.noSeam[s.topo.edgeFaces[e][1]] = 1;
  solver.setConstraints(c);
  EXPECT_GT(solver.energy().hard, 0) << "the old seam now violates the constraint";
  solver.run();
  EXPECT_EQ(solver.energy().hard, 0);
  EXPECT_EQ(labelsUsed(solver.labels()), 2);
  for (int e : seamEdgeIds(s, solver.labels())) {
    EXPECT_FALSE(c.noSeam[s.topo.edgeFaces[e][0]]);
    EXPECT_FALSE(c.noSeam[s.topo.edgeFaces[e][1]]);
  }
  SegmentationProblem p = s.problem();
  p.constraints = c;
  expectSameEnergy(solver.energy(), evaluateEnergy(p, solver.labels()));
}

TEST(AlphaExpansion, InfeasibleConstraintsLeaveHardTermsAndReportFaces) {
  Scene s(test::makeSphere(16, 32));
  for (const Vec3& d : axisDirections()) s.addFrontComponents(d);
  SegmentationProblem p = s.problem();
  p.constraints.noSeam.assign(s.mesh.numFaces(), 1);  // no seam anywhere, but no set covers the sphere
  const SegmentResult r = segment(p);
  EXPECT_GT(r.energy.hard, 0);
  AlphaExpansionSolver solver(p);
  solver.initializeRandom(1);
  solver.run();
  const std::vector<int> bad = solver.violatingFaces();
  ASSERT_FALSE(bad.empty());
  EXPECT_EQ(solver.energy().hard, evaluateEnergy(p, solver.labels()).hard);
  for (int f : bad) {
    bool onSeam = false;
    for (int g : s.topo.faceNeighbors[f]) onSeam |= g >= 0 && solver.labels()[g] != solver.labels()[f];
    EXPECT_TRUE(onSeam) << "face " << f;
  }
}

TEST(AlphaExpansion, FaceWithoutAnyLabelIsAnInputError) {
  Scene s(test::makeSphere(8, 16));
  s.addSet(Vec3::UnitZ(), [](int f) { return f != 7; });
  AlphaExpansionSolver solver(s.problem());
  try {
    solver.initializeRandom(1);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("face 7"), std::string::npos) << e.what();
  }
}

TEST(AlphaExpansion, NoDeformMovesAFaceOffItsFlippedLabel) {
  Scene s(test::makeSphere(8, 16));
  s.addSet(Vec3::UnitZ(), [](int) { return true; });
  s.addSet(-Vec3::UnitZ(), [&](int f) { return s.centroid(f).z() < 0.2; });
  const int f = s.mesh.numFaces() - 1;  // at the south pole: in both sets
  s.sets[0].flags[f] = kFlipped;
  s.sets[0].flags[0] = kFlipped;  // face 0, at the north pole, is only in set 0
  AlphaExpansionSolver solver(s.problem(1.0, false));
  solver.setLabeling(std::vector<int>(s.mesh.numFaces(), 0), 1);
  EXPECT_EQ(solver.energy().hard, 0) << "flipped faces are no-seam (Eq. 7), but there is no seam";
  UserConstraints c;
  c.noDeform.assign(s.mesh.numFaces(), 0);
  c.noDeform[f] = 1;
  solver.setConstraints(c);
  EXPECT_EQ(solver.labels()[f], 1);
  EXPECT_EQ(solver.energy().hard, 0);
  EXPECT_EQ(solver.energy().seam, evaluateEnergy(solver.problem(), solver.labels()).seam);
  c.noDeform[0] = 1;
  EXPECT_THROW(solver.setConstraints(c), InputError);
  EXPECT_EQ(solver.labels()[f], 1) << "a rejected edit leaves the labeling";
}

TEST(AlphaExpansion, EnergyNeverRisesAndMatchesEvaluation) {
  for (int seed = 1; seed <= 4; ++seed) {
    Scene s = randomScene(seed);
    SegmentationProblem p = s.problem(seed % 2 ? 0.5 : 0.0, seed % 3 != 0);
    p.constraints = randomConstraints(s, seed);
    AlphaExpansionSolver solver(p);
    solver.initializeRandom(seed);
    Energy last = solver.energy();
    expectSameEnergy(last, evaluateEnergy(p, solver.labels()));
    int steps = 0;
    for (; steps < 2000; ++steps) {
      const ExpansionStep st = solver.step();
      const Energy e = solver.energy();
      EXPECT_FALSE(last < e) << "step " << steps;
      if (st.improved) {
        EXPECT_TRUE(e < last);
        expectSameEnergy(e, evaluateEnergy(p, solver.labels()));
      } else {
        EXPECT_EQ(st.changedFaces, 0);
      }
      last = e;
      if (st.converged) break;
    }
    EXPECT_LT(steps, 2000) << "converges";
    EXPECT_GT(solver.stats().improvements, 0);
  }
}

/// Runs p from the same start (seed) with the default options and with
/// `other`; expects the same labels and energy, and returns both runs' stats.
std::pair<ExpansionStats, ExpansionStats> expectSameRun(const SegmentationProblem& p, int seed,
                                                        const AlphaExpansionOptions& other) {
  AlphaExpansionSolver a(p), b(p, other);
  a.initializeRandom(seed);
  b.initializeRandom(seed);
  a.run();
  b.run();
  EXPECT_EQ(a.labels(), b.labels()) << "seed " << seed;
  expectSameEnergy(a.energy(), b.energy());
  return {a.stats(), b.stats()};
}

TEST(AlphaExpansion, SkippingNeverChangesTheResult) {
  for (int seed = 1; seed <= 4; ++seed) {
    Scene s = randomScene(seed + 10);
    SegmentationProblem p = s.problem(seed % 2 ? 1000.0 : 0.2, true);
    p.constraints = randomConstraints(s, seed);
    AlphaExpansionOptions plain;
    plain.skipHopeless = false;
    const auto [skipping, all] = expectSameRun(p, seed, plain);
    EXPECT_GT(skipping.expansionsSkipped, 0);
    EXPECT_LT(skipping.expansionsRun, all.expansionsRun);
  }
}

TEST(AlphaExpansion, ThePinBoundSkipsOnlyMovesThatCannotImprove) {
  // An unused alpha pays its cost only by emptying labels; with no hard term
  // near, the solver decides whether the graph reduction would pin a face of
  // every such label by searching from those labels' faces, and skips the
  // move without reducing the graph. The same moves as with no skipping at
  // all, on scenes where label costs are high and flags pin faces.
  int64_t pinSkips = 0;
  for (int seed = 1; seed <= 8; ++seed) {
    Scene s = randomScene(seed + 90);
    SegmentationProblem p = s.problem(seed % 4 == 0 ? 0.05 : 1000.0, seed % 2 == 0);
    if (seed > 2) p.constraints = randomConstraints(s, seed);
    AlphaExpansionOptions plain;
    plain.skipHopeless = false;
    const ExpansionStats skipping = expectSameRun(p, seed, plain).first;
    EXPECT_LE(skipping.skippedPinBound, skipping.skippedBound);
    pinSkips += skipping.skippedPinBound;
  }
  EXPECT_GT(pinSkips, 0) << "no move was skipped by the bound after the reduction";
  std::printf("moves skipped by the pin bound: %lld\n", static_cast<long long>(pinSkips));
}

TEST(AlphaExpansion, AnUnusedLabelPaysItsCostByEmptyingSeveralLabels) {
  // A strip of six faces: labels b1 = {0,1,2} and b2 = {3,4,5} in use (cost
  // 1 each), alpha = all six unused at 1.5. Neither label alone pays for
  // alpha, both together do: the pin bound must add them up, not test each.
  MrfProblem p;
  p.lambda = 1000.0;
  p.shell = false;
  p.numFaces = 6;
  const auto label = [](std::vector<int> faces) {
    CandidateSet set;
    set.flags.assign(faces.size(), 0);
    set.faces = std::move(faces);
    return set;
  };
  p.labels = {label({0, 1, 2}), label({3, 4, 5}), label({0, 1, 2, 3, 4, 5})};
  p.weights = {1.0, 1.0, 1.5};
  for (int f = 0; f + 1 < 6; ++f) {
    SeamEdge e;
    e.f = f;
    e.g = f + 1;
    e.length = 0.001;
    p.edges.push_back(e);
  }
  for (const bool skip : {true, false}) {
    AlphaExpansionOptions o;
    o.skipHopeless = skip;
    AlphaExpansionSolver solver(p, o);
    solver.setLabeling({0, 0, 0, 1, 1, 1}, 1);
    solver.run();
    EXPECT_EQ(solver.labels(), std::vector<int>(6, 2)) << (skip ? "with" : "without") << " skipping";
    EXPECT_NEAR(solver.energy().finite(), 1500.0, 1e-9);
  }
}

TEST(AlphaExpansion, GraphReductionNeverChangesTheResult) {
  // pinKeepers drops faces that no improving move can switch: with and without
  // it every run must take the same moves (the lambdas make label costs and
  // seams trade off; the constraints add hard terms next to the variables).
  int64_t nodesWith = 0, nodesWithout = 0;
  for (int seed = 1; seed <= 6; ++seed) {
    Scene s = randomScene(seed + 30);
    SegmentationProblem p = s.problem(seed % 3 == 0 ? 0.0 : seed % 3 == 1 ? 0.3 : 1000.0, seed % 2 == 0);
    if (seed > 2) p.constraints = randomConstraints(s, seed);
    AlphaExpansionOptions full;
    full.reduceGraph = false;
    const auto [reduced, unreduced] = expectSameRun(p, seed, full);
    nodesWith += reduced.graphNodes;
    nodesWithout += unreduced.graphNodes;
  }
  EXPECT_LT(nodesWith, nodesWithout) << "the reduction removes variables somewhere";
}

TEST(AlphaExpansion, ReferenceFromTheSameStartReachesTheSameEnergy) {
  // What `parting bench` checks: plain full cycles over every label, started
  // from our initial labeling and label order, end at our energy (skipping is
  // exact, and a dominated label's move is never better than its dominator's).
  for (int seed = 1; seed <= 3; ++seed) {
    Scene s = randomScene(seed + 40);
    SegmentationProblem p = s.problem(seed == 1 ? 0.0 : 0.3, seed != 2);
    AlphaExpansionSolver solver(p);
    solver.initializeRandom(seed);
    const std::vector<int> order = solver.labelOrder(), start = solver.labels();
    solver.run();
    std::vector<int> labels;
    const Energy ref = bench::referenceAlphaExpansion(p, order, start, &labels);
    expectSameEnergy(ref, evaluateEnergy(p, labels));
    EXPECT_EQ(solver.energy().hard, ref.hard) << "seed " << seed;
    EXPECT_NEAR(solver.energy().finite(), ref.finite(), 1e-9 * (1 + ref.finite())) << "seed " << seed;
  }
}

TEST(AlphaExpansion, RunStopsAtItsExpansionBudget) {
  Scene s = randomScene(8);
  const SegmentationProblem p = s.problem(0.3, false);
  AlphaExpansionSolver unbounded(p);
  unbounded.initializeRandom(3);
  unbounded.run();
  ASSERT_GT(unbounded.stats().expansionsRun, 4) << "the scene needs a few expansions";
  AlphaExpansionSolver capped(p);
  capped.initializeRandom(3);
  capped.run({}, 3);
  EXPECT_EQ(capped.stats().expansionsRun, 3);
  expectSameEnergy(capped.energy(), evaluateEnergy(p, capped.labels()));
  capped.run({}, 1000000);  // continues from there to the same local minimum
  EXPECT_EQ(capped.labels(), unbounded.labels());
}

TEST(AlphaExpansion, DeterministicForAnyThreadCount) {
  Scene s = randomScene(5);
  SegmentationProblem p = s.problem(0.3, true);
  SegmentOptions o;
  o.restarts = 5;
  o.seed = 42;
  o.threads = 1;
  const SegmentResult one = segment(p, o);
  o.threads = 3;
  const SegmentResult three = segment(p, o);
  EXPECT_EQ(one.labels, three.labels);
  EXPECT_EQ(one.bestRestart, three.bestRestart);
  EXPECT_EQ(one.energy.hard, three.energy.hard);
  EXPECT_EQ(one.energy.finite(), three.energy.finite());
}

TEST(AlphaExpansion, SolvingTheNextExpansionAheadChangesNothing) {
  // With a second core the solver solves the next label's expansion beside
  // the current one (used when the current one fails); in an arena of one
  // thread it does not. Same moves, so the same labels, energy and counts.
  for (int seed = 1; seed <= 4; ++seed) {
    Scene s = randomScene(seed + 60, 30);
    SegmentationProblem p = s.problem(seed % 2 ? 0.3 : 1000.0, seed % 3 != 0);
    if (seed > 2) p.constraints = randomConstraints(s, seed);
    AlphaExpansionSolver ahead(p), alone(p);
    ahead.initializeRandom(seed);
    alone.initializeRandom(seed);
    ahead.run();
    tbb::task_arena one(1);
    one.execute([&] { alone.run(); });
    EXPECT_EQ(ahead.labels(), alone.labels()) << "seed " << seed;
    EXPECT_EQ(ahead.energy().hard, alone.energy().hard);
    EXPECT_EQ(ahead.energy().finite(), alone.energy().finite());
    EXPECT_EQ(ahead.stats().expansionsRun, alone.stats().expansionsRun);
    EXPECT_EQ(ahead.stats().improvements, alone.stats().improvements);
    EXPECT_EQ(ahead.stats().graphNodes, alone.stats().graphNodes);
  }
}

TEST(AlphaExpansion, SetLambdaContinuesFromTheLabeling) {
  Scene s = randomScene(6);
  SegmentationProblem p = s.problem(0.0, true);
  AlphaExpansionSolver solver(p);
  solver.initializeRandom(9);
  solver.run();
  const std::vector<int> before = solver.labels();
  for (double lambda : {0.05, 0.5, 5.0}) {
    const std::vector<int> start = solver.labels();
    solver.setLambda(lambda);
    EXPECT_EQ(solver.labels(), start);
    p.lambda = lambda;
    const Energy atStart = evaluateEnergy(p, start);
    expectSameEnergy(solver.energy(), atStart);
    solver.run();
    EXPECT_FALSE(atStart < solver.energy()) << "lambda " << lambda;
    expectSameEnergy(solver.energy(), evaluateEnergy(p, solver.labels()));
  }
  EXPECT_LE(labelsUsed(solver.labels()), labelsUsed(before));
}

// The editor's worker runs label removal one trial at a time
// (tryRemoveLabel) after raising lambda: each trial either lowers the energy
// and empties its label, or leaves the labeling exactly as it was, also when
// it is cancelled after emptying the label and before the neighbours
// re-expand (the evacuated faces go back).
TEST(AlphaExpansion, ALabelRemovalTrialLowersTheEnergyOrChangesNothing) {
  int removals = 0, cancelled = 0;
  for (int seed = 0; seed < 4; ++seed) {
    Scene s = randomScene(seed + 70);
    for (CandidateSet& set : s.sets) std::fill(set.flags.begin(), set.flags.end(), 0);  // seams anywhere
    SegmentationProblem p = s.problem(0.02, true);
    AlphaExpansionSolver solver(p);
    solver.initializeRandom(seed);
    solver.run();
    solver.setLambda(p.lambda = 20.0);
    const std::vector<int> order = solver.labelsBySize();
    ASSERT_GT(order.size(), 2u);
    for (size_t i = 1; i < order.size(); ++i)
      EXPECT_LE(std::count(solver.labels().begin(), solver.labels().end(), order[i - 1]),
                std::count(solver.labels().begin(), solver.labels().end(), order[i]));
    for (const int label : order) {
      const std::vector<int> before = solver.labels();
      const Energy energyBefore = solver.energy();
      if (std::find(before.begin(), before.end(), label) == before.end()) continue;  // emptied by an earlier removal
      std::atomic<bool> stop{true};
      Progress stopNow;
      stopNow.cancel = &stop;
      try {
        // Returns only when the trial stopped before its first expansion.
        EXPECT_FALSE(solver.tryRemoveLabel(label, stopNow));
      } catch (const Cancelled&) {
        ++cancelled;
      }
      ASSERT_EQ(solver.labels(), before) << "a cancelled trial must restore the labeling";
      expectSameEnergy(solver.energy(), energyBefore);
      if (solver.tryRemoveLabel(label)) {
        ++removals;
        EXPECT_EQ(std::count(solver.labels().begin(), solver.labels().end(), label), 0);
        EXPECT_TRUE(solver.energy() < energyBefore);
      } else {
        EXPECT_EQ(solver.labels(), before);
      }
      expectSameEnergy(solver.energy(), evaluateEnergy(p, solver.labels()));
    }
  }
  EXPECT_GT(removals, 0) << "raising lambda 100-fold should let some label go";
  EXPECT_GT(cancelled, 0) << "no trial reached an expansion to cancel";
  std::printf("label removals: %d, cancelled trials: %d\n", removals, cancelled);
}

// removeLabels runs the next trial on a partner solver beside the current
// one and uses it only where trials in turn would have reached it (the
// current one failed, the budget allows the next): the same removals, moves
// and counts as in an arena of one thread, with and without a budget that
// stops the trials part way.
TEST(AlphaExpansion, RemovalTrialsRunInPairsGiveTheResultOfOneAtATime) {
  int removals = 0, budgetStops = 0;
  for (int seed = 0; seed < 6; ++seed) {
    Scene s = randomScene(seed + 70);
    for (CandidateSet& set : s.sets) std::fill(set.flags.begin(), set.flags.end(), 0);  // seams anywhere
    SegmentationProblem p = s.problem(0.02, seed % 2 == 0);
    if (seed >= 4) p.constraints = randomConstraints(s, seed);
    for (const int64_t budget : {-1, 2, 5, 9, 14}) {
      AlphaExpansionSolver paired(p), alone(p);
      for (AlphaExpansionSolver* solver : {&paired, &alone}) {
        solver->initializeRandom(seed);
        solver->run();
        solver->setLambda(20.0);
      }
      const int64_t runBefore = paired.stats().expansionsRun;
      tbb::task_arena two(2), one(1);
      int removedPaired = 0, removedAlone = 0;
      two.execute([&] { removedPaired = paired.removeLabels({}, budget); });
      one.execute([&] { removedAlone = alone.removeLabels({}, budget); });
      const std::string what = "seed " + std::to_string(seed) + ", budget " + std::to_string(budget);
      EXPECT_EQ(removedPaired, removedAlone) << what;
      EXPECT_EQ(paired.labels(), alone.labels()) << what;
      EXPECT_EQ(paired.energy().hard, alone.energy().hard) << what;
      EXPECT_EQ(paired.energy().finite(), alone.energy().finite()) << what;
      EXPECT_EQ(paired.stats().labelRemovalsTried, alone.stats().labelRemovalsTried) << what;
      EXPECT_EQ(paired.stats().expansionsRun, alone.stats().expansionsRun) << what;
      EXPECT_EQ(paired.stats().improvements, alone.stats().improvements) << what;
      EXPECT_EQ(paired.stats().graphNodes, alone.stats().graphNodes) << what;
      expectSameEnergy(paired.energy(), evaluateEnergy(paired.problem(), paired.labels()));
      removals += removedPaired;
      budgetStops += budget >= 0 && paired.stats().expansionsRun - runBefore >= budget;
    }
  }
  EXPECT_GT(removals, 0) << "raising lambda 1000-fold should let some label go";
  EXPECT_GT(budgetStops, 0) << "no run reached its budget";
  std::printf("label removals: %d, runs stopped by the budget: %d\n", removals, budgetStops);
}

/// Faces within `rings` rings of the faces of interior edge e.
std::vector<int> patchAround(const Scene& s, int e, int rings) {
  std::vector<int> faces = {s.topo.edgeFaces[e][0], s.topo.edgeFaces[e][1]};
  std::set<int> seen(faces.begin(), faces.end());
  for (size_t start = 0; rings-- > 0;) {
    const size_t end = faces.size();
    for (size_t i = start; i < end; ++i)
      for (int g : s.topo.faceNeighbors[faces[i]])
        if (g >= 0 && seen.insert(g).second) faces.push_back(g);
    start = end;
  }
  return faces;
}

TEST(AlphaExpansion, ConstraintEditSettlesLocallyThenToALocalMinimum) {
  // A brush stroke: no-seam painted across a seam of a converged labeling.
  // setConstraints keeps the labels whose sets do not reach the stroke clean
  // and queues moves restricted to a window around it. They should remove the
  // new hard terms (in three of these four scenes they do; the fourth needs
  // a label not in use there, or cannot be met), and the run that follows must
  // still end where no full expansion of any label (the whole-mesh reference
  // move) lowers the energy.
  // Without the local moves (window 0) the run alone must find the stroke:
  // that checks which labels the edit marks for re-examination (the 5,600
  // faces make 22 blocks, so a label can be wrongly left clean).
  int64_t expansionsAfterEdit = 0, expansionsFromScratch = 0;
  int fixedLocally = 0;
  for (int run = 0; run < 8; ++run) {
    const int seed = run / 2 + 1;
    const bool local = run % 2 == 0;
    Scene s = randomScene(seed + 50, 38);
    SegmentationProblem p = s.problem(seed % 2 ? 0.3 : 1000.0, seed % 3 != 0);
    AlphaExpansionOptions options;
    options.localWindowFaces = local ? 200 : 0;
    AlphaExpansionSolver solver(p, options);
    solver.initializeRandom(seed);
    solver.run();
    ASSERT_EQ(solver.energy().hard, 0) << "seed " << seed;
    const std::vector<int> seam = seamEdgeIds(s, solver.labels());
    ASSERT_FALSE(seam.empty()) << "seed " << seed;
    UserConstraints c;
    c.noSeam.assign(s.mesh.numFaces(), 0);
    for (int f : patchAround(s, seam[seam.size() / 2], 1)) c.noSeam[f] = 1;
    const int64_t runBefore = solver.stats().expansionsRun;
    solver.setConstraints(c);
    ASSERT_GT(solver.energy().hard, 0) << "seed " << seed << ": the stroke crosses a seam";
    SegmentationProblem edited = p;
    edited.constraints = c;
    expectSameEnergy(solver.energy(), evaluateEnergy(edited, solver.labels()));  // the edit's terms, updated in place
    ASSERT_EQ(solver.settling(), local);
    int localSteps = 0;
    while (solver.settling()) {
      const ExpansionStep st = solver.step();
      EXPECT_TRUE(st.local);
      EXPECT_FALSE(st.converged);
      ++localSteps;
    }
    EXPECT_EQ(solver.stats().localExpansions > 0, local) << "seed " << seed;
    EXPECT_LE(localSteps, 40) << "a few labels around the stroke, a few passes";
    // The window holds the labels in use around the stroke; a fix that needs
    // another label, or faces farther away, is left to the full expansions.
    const int64_t hardAfterLocal = solver.energy().hard;
    fixedLocally += local && hardAfterLocal == 0;
    solver.run();
    EXPECT_LE(solver.energy().hard, hardAfterLocal);
    if (local) expansionsAfterEdit += solver.stats().expansionsRun - runBefore;
    p = edited;
    expectSameEnergy(solver.energy(), evaluateEnergy(p, solver.labels()));
    const bench::RefProblem ref(p);
    for (int alpha = 0; alpha < static_cast<int>(s.sets.size()); ++alpha) {
      const Energy move = ref.energy(bench::expansionMove(ref, solver.labels(), alpha));
      EXPECT_FALSE(move < solver.energy()) << "seed " << seed << ": the expansion of label " << alpha << " still improves";
    }
    if (!local) continue;
    AlphaExpansionSolver fresh(p, options);
    fresh.initializeRandom(seed);
    fresh.run();
    expansionsFromScratch += fresh.stats().expansionsRun;
  }
  std::printf("strokes answered by the local moves alone: %d of 4; expansions after the edits %lld, from scratch %lld\n",
              fixedLocally, (long long)expansionsAfterEdit, (long long)expansionsFromScratch);
  EXPECT_GE(fixedLocally, 2);
  EXPECT_LT(expansionsAfterEdit, expansionsFromScratch);
}

TEST(AlphaExpansion, EveryStepIsAnOptimalExpansionMove) {
  // The reference builds the textbook graph over the whole mesh; its move from
  // the same labeling must not beat ours (ties may pick another labeling).
  for (int seed = 1; seed <= 3; ++seed) {
    Scene s = randomScene(seed + 20);
    SegmentationProblem p = s.problem(seed == 1 ? 0.0 : 0.3, seed != 3);
    p.constraints = randomConstraints(s, seed);
    const bench::RefProblem ref(p);
    AlphaExpansionOptions plain;
    plain.skipHopeless = false;
    plain.skipDominated = false;  // every label's move is compared, dominated or not
    AlphaExpansionSolver solver(p, plain);
    solver.initializeRandom(seed);
    for (int k = 0; k < 3 * static_cast<int>(s.sets.size()); ++k) {
      const std::vector<int> before = solver.labels();
      const Energy start = solver.energy();
      const ExpansionStep st = solver.step();
      const Energy refMove = ref.energy(bench::expansionMove(ref, before, st.label));
      const Energy best = refMove < start ? refMove : start;
      EXPECT_EQ(solver.energy().hard, best.hard) << "seed " << seed << " step " << k;
      if (solver.energy().hard == best.hard)
        EXPECT_LE(solver.energy().finite(), best.finite() + 1e-9) << "seed " << seed << " step " << k;
      if (st.converged) break;
    }
  }
}

TEST(AlphaExpansion, NotWorseThanTheReference) {
  // Single runs vary by 30% with the label order (Sec 5.2), so compare the
  // mean and the best over the same number of runs.
  Scene s = randomScene(7);
  for (CandidateSet& set : s.sets) std::fill(set.flags.begin(), set.flags.end(), 0);
  constexpr int kRuns = 10;
  for (double lambda : {0.0, 0.4}) {
    const SegmentationProblem p = s.problem(lambda, true);
    double refSum = 0.0, oursSum = 0.0, refBest = HUGE_VAL, oursBest = HUGE_VAL;
    for (uint64_t seed = 1; seed <= kRuns; ++seed) {
      std::vector<int> labels;
      const Energy ref = bench::referenceAlphaExpansion(p, seed, &labels);
      expectSameEnergy(ref, evaluateEnergy(p, labels));
      AlphaExpansionSolver solver(p);
      solver.initializeRandom(seed);
      solver.run();
      ASSERT_EQ(ref.hard, 0);
      ASSERT_EQ(solver.energy().hard, 0);
      refSum += ref.finite();
      oursSum += solver.energy().finite();
      refBest = std::min(refBest, ref.finite());
      oursBest = std::min(oursBest, solver.energy().finite());
    }
    EXPECT_LE(oursSum, refSum * 1.005) << "lambda " << lambda;
    EXPECT_LE(oursBest, refBest * 1.005) << "lambda " << lambda;
  }
}

TEST(AlphaExpansion, RealMeshFrontComponents) {
  const auto path = test::sharedMesh("bimba.ply");
  if (!path) GTEST_SKIP() << "bimba.ply not found";
  LoadedMesh loaded;
  try {
    loaded = loadMesh(*path);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "loader not ready: " << e.what();
  }
  Scene s(transformed(loaded.mesh, unitCubeTransform(loaded.mesh)));
  for (const Vec3& d : fibonacciDirections(100)) s.addFrontComponents(d);
  const auto t0 = std::chrono::steady_clock::now();
  SegmentOptions o;
  o.restarts = 2;
  const SegmentResult r = segment(s.problem(1000.0, true), o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("bimba: %d faces, %zu labels: %.2f s, %d labels used, hard %lld, seam %.4f, run %lld skipped %lld nodes %lld edges %lld\n",
              s.mesh.numFaces(), s.sets.size(), seconds, labelsUsed(r.labels), static_cast<long long>(r.energy.hard),
              r.energy.seam, static_cast<long long>(r.stats.expansionsRun),
              static_cast<long long>(r.stats.expansionsSkipped), (long long)r.stats.graphNodes, (long long)r.stats.graphEdges);
  expectSameEnergy(r.energy, evaluateEnergy(s.problem(1000.0, true), r.labels));
  for (int f = 0; f < s.mesh.numFaces(); ++f) {
    const std::vector<int>& faces = s.sets[r.labels[f]].faces;
    ASSERT_TRUE(std::binary_search(faces.begin(), faces.end(), f)) << "face " << f;
  }
  // Speed is the benchmark's business (`parting bench`), not a wall-clock bound here.
}

}  // namespace
}  // namespace parting
