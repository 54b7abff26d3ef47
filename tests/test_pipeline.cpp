// End-to-end known answers of the whole method (core/pipeline.h), in process.
#include "core/check.h"
#include "core/pipeline.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <cstdio>
#include <set>

using namespace parting;

namespace {

LoadedMesh asLoaded(const TriMesh& mesh) { return loadedFromMemory(mesh, "(generated)"); }

PipelineOptions fastOptions() {
  PipelineOptions o;
  o.directions = 200;
  o.restarts = 2;
  o.threads = 2;
  return o;
}

// Every part of a result, as in-memory meshes (part_NN.obj's layout), with its direction.
struct PartMeshes {
  std::vector<TriMesh> meshes;
  std::vector<Vec3> directions;
};

PartMeshes partMeshes(const PipelineResult& r) {
  PartMeshes out;
  out.meshes = test::emittedParts(r.deformed);
  for (const Part& p : r.deformed.parts) out.directions.push_back(p.direction);
  return out;
}

void expectHeightFields(const PipelineResult& r, bool shell) { test::expectHeightFields(r.deformed, shell); }

PipelineResult run(const TriMesh& mesh, const PipelineOptions& o) {
  const PreparedMesh prepared = prepareMesh(asLoaded(mesh));
  return runPipeline(prepared, {}, o);
}

}  // namespace

TEST(Pipeline, HemisphereIsOnePart) {
  PipelineOptions o = fastOptions();
  o.shell = true;
  const PipelineResult r = run(test::makeHemisphere(6, 32), o);
  EXPECT_EQ(r.deformed.parts.size(), 1u);
  expectHeightFields(r, o.shell);
}

TEST(Pipeline, ClosedSphereNeedsTwoParts) {
  // The axis directions are sampled exactly, and a UV sphere with an even ring
  // count has its equator on a vertex ring: the classic two-piece mold.
  PipelineOptions o = fastOptions();
  o.shell = true;
  const PipelineResult r = run(test::makeSphere(16, 32), o);
  EXPECT_EQ(r.deformed.parts.size(), 2u);
  expectHeightFields(r, o.shell);
}

TEST(Pipeline, OverlappingRampIsSplit) {
  // Fig. 2: every face satisfies C1 for +z, but the ramp overlaps itself.
  PipelineOptions o = fastOptions();
  o.gamma = 0.0;
  const PipelineResult r = run(test::makeSpiralRamp(1.5, 96, 4), o);
  EXPECT_GE(r.deformed.parts.size(), 2u);
  expectHeightFields(r, o.shell);
}

TEST(Pipeline, GammaZeroGivesZeroArapResidual) {
  PipelineOptions o = fastOptions();
  o.gamma = 0.0;
  const PipelineResult r = run(test::makeSphere(12, 24), o);
  EXPECT_EQ(r.deformed.violatingBefore, 0);
  EXPECT_EQ(r.deformed.remeshedFaces, 0);
  EXPECT_DOUBLE_EQ(r.deformed.arapResidual, 0.0);
  expectHeightFields(r, o.shell);
}

TEST(Pipeline, SmallBuildVolumeForcesMoreParts) {
  const TriMesh sphere = test::makeSphere(16, 32, 1.0);
  PipelineOptions o = fastOptions();
  const size_t free = run(sphere, o).deformed.parts.size();
  o.buildVolume = Vec3(1.2, 1.2, 1.2);  // the sphere is 2 x 2 x 2
  const PipelineResult r = run(sphere, o);
  EXPECT_GT(r.deformed.parts.size(), free);
  const PartMeshes parts = partMeshes(r);
  for (size_t p = 0; p < parts.meshes.size(); ++p)
    EXPECT_TRUE(checkC4(parts.meshes[p], parts.directions[p], *o.buildVolume).ok) << "part " << p;
  expectHeightFields(r, o.shell);
}

TEST(Pipeline, SameSeedSameLabelsAcrossThreadCounts) {
  const TriMesh mesh = test::makeSphere(12, 24);
  PipelineOptions o = fastOptions();
  o.threads = 1;
  const PipelineResult a = run(mesh, o);
  o.threads = 2;
  const PipelineResult b = run(mesh, o);
  EXPECT_EQ(a.segmentation.labels, b.segmentation.labels);
}

TEST(Pipeline, ShellNeverEmitsInterlockingSeams) {
  // Without the shell constraint the default model's parts interlock somewhere
  // (C3 fails on the result); with it, parting either meets C3 or refuses.
  const TriMesh model = test::makeDefaultModelForTests();
  PipelineOptions o = fastOptions();
  o.directions = 100;
  const PipelineResult free = run(model, o);
  const PartMeshes parts = partMeshes(free);
  bool interlocks = false;
  for (const CheckItem& item : checkC3(parts.meshes, parts.directions)) interlocks |= !item.ok;
  EXPECT_TRUE(interlocks) << "expected the unconstrained segmentation to interlock somewhere";
  o.shell = true;
  try {
    const PipelineResult shell = run(model, o);
    const PartMeshes sp = partMeshes(shell);
    for (const CheckItem& item : checkC3(sp.meshes, sp.directions)) EXPECT_TRUE(item.ok) << item.detail;
  } catch (const InfeasibleError& e) {
    EXPECT_NE(std::string(e.what()).find("shell constraint (C3)"), std::string::npos) << e.what();
    EXPECT_FALSE(e.faces().empty());
  }
}

TEST(Pipeline, GammaSweepTradesPartsForDeformation) {
  // Table 1: relaxing by gamma lets sets absorb small back-facing regions, so
  // fewer parts are needed and ARAP has work to do. Parts are not strictly
  // monotone in gamma (bigger sets also carry more flipped faces, where seams
  // are forbidden), so the ends of the sweep are compared: gamma = 0 has no
  // flipped faces (zero residual) and needs more parts than any relaxed run.
  const auto path = test::sharedMesh("spot.ply");
  if (!path) GTEST_SKIP() << "../shared/meshes/spot.ply not present";
  const PreparedMesh prepared = prepareMesh(loadMesh(*path));
  PipelineOptions o = fastOptions();
  o.restarts = 4;
  o.repairRounds = 0;  // the paper's method alone: the repair trades parts for deviation on its own
  o.gamma = 0.0;
  const PipelineResult strict = runPipeline(prepared, {}, o);
  EXPECT_EQ(strict.deformed.arapResidual, 0.0);
  expectHeightFields(strict, false);
  std::printf("gamma 0.000: %zu parts, ARAP residual 0\n", strict.deformed.parts.size());
  for (double gamma : {0.005, 0.05, 0.2}) {
    o.gamma = gamma;
    const PipelineResult r = runPipeline(prepared, {}, o);
    EXPECT_LT(r.deformed.parts.size(), strict.deformed.parts.size()) << "gamma " << gamma;
    EXPECT_GT(r.deformed.arapResidual, 0.0) << "gamma " << gamma;
    expectHeightFields(r, false);
    std::printf("gamma %.3f: %zu parts, ARAP residual %.4g\n", gamma, r.deformed.parts.size(), r.deformed.arapResidual);
  }
}

TEST(Pipeline, PartsFarFromTheirInputGiveUpTheirFlippedFaces) {
  // repairFailingParts: a part whose deformed surface ends farther from its
  // input than maxPartDeviation hands its flipped faces to labels under which
  // they face forward, so fewer faces need deforming and the parts stay
  // height fields. The bound is set below what the unrepaired run reaches, so
  // the repair has to act.
  const PreparedMesh prepared = prepareMesh(asLoaded(test::makeDefaultModelForTests()));
  PipelineOptions o = fastOptions();
  o.repairRounds = 0;
  o.runnersUp = 0;  // the repair itself, not the choice among restarts before it
  const PipelineResult plain = runPipeline(prepared, {}, o);
  ASSERT_EQ(plain.repairRounds, 0);
  ASSERT_EQ(plain.deformed.partDeviation.size(), plain.deformed.parts.size());
  const double worst = *std::max_element(plain.deformed.partDeviation.begin(), plain.deformed.partDeviation.end());
  ASSERT_GT(worst, 0.0) << "the default model's sets absorb back faces, so some part must be deformed";
  ASSERT_GT(plain.deformed.violatingBefore, 0);

  o.repairRounds = 1;
  o.maxPartDeviation = 0.5 * worst;
  const PipelineResult repaired = runPipeline(prepared, {}, o);
  EXPECT_EQ(repaired.repairRounds, 1);
  EXPECT_GT(repaired.repairedEntries, 0);
  EXPECT_LT(repaired.deformed.violatingBefore, plain.deformed.violatingBefore);
  EXPECT_EQ(repaired.segmentation.energy.hard, 0);
  expectHeightFields(repaired, false);
  // The taken-out entries are gone from the sets the result reports.
  int64_t plainEntries = 0, repairedEntries = 0;
  for (const CandidateSet& s : plain.sets) plainEntries += static_cast<int64_t>(s.faces.size());
  for (const CandidateSet& s : repaired.sets) repairedEntries += static_cast<int64_t>(s.faces.size());
  EXPECT_EQ(plainEntries - repairedEntries, repaired.repairedEntries);
  std::printf("worst part %.4f of the diagonal, C1 violations %d; bound %.4f: %d violations, %zu parts (was %zu)\n",
              worst, plain.deformed.violatingBefore, o.maxPartDeviation, repaired.deformed.violatingBefore,
              repaired.deformed.parts.size(), plain.deformed.parts.size());
}

TEST(Pipeline, ARunnerUpThatNeedsNoRepairIsTakenBeforeRepairing) {
  // preferRunnerUp: when the lowest-energy restart has a part farther from its
  // input than the bound, a restart of higher energy whose parts all stay
  // within it is emitted instead, unrepaired. The bound is set just below the
  // best restart's worst part, so that restart needs the repair.
  const PreparedMesh prepared = prepareMesh(asLoaded(test::makeDefaultModelForTests()));
  PipelineOptions o = fastOptions();
  o.restarts = 8;
  o.repairRounds = 0;
  const PipelineResult best = runPipeline(prepared, {}, o);
  ASSERT_FALSE(best.runnerUp);  // no repair asked for: the lowest energy, as Sec 5.2 has it
  const double worst = *std::max_element(best.deformed.partDeviation.begin(), best.deformed.partDeviation.end());
  ASSERT_GT(worst, 0.0);

  o.repairRounds = 1;
  o.maxPartDeviation = 0.99 * worst;
  o.runnersUp = 7;
  const PipelineResult r = runPipeline(prepared, {}, o);
  ASSERT_TRUE(r.runnerUp) << "no other restart of 8 stays within " << o.maxPartDeviation;
  EXPECT_NE(r.segmentation.bestRestart, best.segmentation.bestRestart);
  EXPECT_EQ(r.repairRounds, 0);
  EXPECT_EQ(r.segmentation.energy.hard, 0);
  for (const double d : r.deformed.partDeviation) EXPECT_LE(d, o.maxPartDeviation);
  expectHeightFields(r, false);
  // The same sets as the best restart's: the runner-up is a labeling of the same problem.
  ASSERT_EQ(r.sets.size(), best.sets.size());
  // Without runners-up the same bound repairs the best restart instead.
  o.runnersUp = 0;
  const PipelineResult repaired = runPipeline(prepared, {}, o);
  EXPECT_FALSE(repaired.runnerUp);
  EXPECT_EQ(repaired.repairRounds, 1);
  std::printf("best restart %d: worst part %.4f; runner-up restart %d: %zu parts, energy %.1f; repaired: %zu parts\n",
              best.segmentation.bestRestart, worst, r.segmentation.bestRestart, r.deformed.parts.size(),
              r.segmentation.energy.finite(), repaired.deformed.parts.size());
}

TEST(Pipeline, ImpossiblePaintedRegionIsNamedBeforeTheSearch) {
  // Sec 5.3: a no-seam mask over a whole closed sphere asks for one part that
  // would have to be a height field all round; parting says so up front.
  const PreparedMesh prepared = prepareMesh(asLoaded(test::makeSphere(8, 16)));
  UserConstraints c;
  c.resize(prepared.unit.numFaces());
  std::fill(c.noSeam.begin(), c.noSeam.end(), 1);
  try {
    runPipeline(prepared, c, fastOptions());
    ADD_FAILURE() << "expected InfeasibleError";
  } catch (const InfeasibleError& e) {
    EXPECT_NE(std::string(e.what()).find("painted constraints cannot be met"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no-seam region"), std::string::npos) << e.what();
    EXPECT_EQ(e.faces().size(), prepared.unit.F.size());
  }
}
