// End to end on real meshes (issue 2, "Real meshes"): `parting segment` with
// modest settings, then `parting check --json` on its output. Every part must
// pass (C1 exact to 1e-9 relative, C2 exact predicates, labels, connectivity),
// and the deviation must stay bounded.
//
// The bounds. The deformation a labeling needs is set by the flipped regions
// the gamma-relaxation absorbed (Sec 4.1), not by the deformation stage, so
// the test does not pin a number measured once. It asserts two properties:
//  * the checker's own limit (CheckOptions::maxDeviation, 5% of the diagonal):
//    beyond it the output is a different shape, not a deformed one;
//  * Fig. 8: deforming first (Sec 6) stays closer to the input than remeshing
//    the same labeling directly (--no-deform, Sec 6.4 alone). The labeling does
//    not depend on --no-deform, so the two runs differ only in that stage.
//    That comparison runs with --repair-rounds 0 on both sides: the repair
//    (PipelineOptions::repairRounds) changes the labeling where the stage it
//    follows did badly, so with it the two runs would no longer share one.
// fertility and vaselion are here because the search used to end on them with
// hard terms left (11 each) and parting refused them; they must now pass.
// Measured with --directions 200 --restarts 2 (Dec 2026), repaired run /
// unrepaired / unrepaired without deformation: spot 1.24% / 4.1% / 5.2%,
// bimba 1.83% / 2.5% / 3.0%. About a minute on 2 cores.
#include "tests/support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace parting {
namespace {

namespace fs = std::filesystem;

struct Case {
  const char* mesh;  // in ../shared/meshes
  const char* args;  // extra `parting segment` options
};

class RealMesh : public testing::TestWithParam<Case> {};

TEST_P(RealMesh, SegmentedPartsPassTheCheckAndStayClose) {
  const Case c = GetParam();
  const auto path = test::sharedMesh(c.mesh);
  if (!path) GTEST_SKIP() << c.mesh << " not found";
  const std::string dir = test::scratchDir(std::string("real_meshes_") + fs::path(c.mesh).stem().string());
  const std::string out = dir + "/out";
  const std::string exe = test::partingExecutable();
  const auto t0 = std::chrono::steady_clock::now();
  std::string log;
  const int rc = test::runCommand(exe + " segment '" + *path + "' -o '" + out + "' --directions 200 --restarts 2 " +
                                      c.args + " --quiet",
                                  &log);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(rc, 0) << log;  // segment runs the checker on its own output too

  std::string checkOut;
  EXPECT_EQ(test::runCommand(exe + " check '" + *path + "' '" + out + "' --json", &checkOut), 0) << checkOut;
  const nlohmann::json report = nlohmann::json::parse(checkOut.substr(checkOut.find('{')));
  EXPECT_TRUE(report.at("ok").get<bool>()) << checkOut;
  EXPECT_EQ(report.at("problems").get<int>(), 0);

  nlohmann::json result;
  std::ifstream(out + "/result.json") >> result;
  const nlohmann::json& totals = result.at("totals");
  const double hausdorff = report.at("hausdorff").get<double>();
  std::printf("%s %s: %d parts, C1 violating %d -> %d after ARAP, %d faces remeshed, Hausdorff %.4f of the "
              "diagonal, %.1f s\n",
              c.mesh, c.args, totals.at("parts").get<int>(), totals.at("faces_violating_c1_before_deformation").get<int>(),
              totals.at("faces_violating_c1_after_deformation").get<int>(), totals.at("faces_remeshed").get<int>(),
              hausdorff, seconds);
  // The writer and the checker sample the same way (CheckOptions::hausdorffSamples,
  // fixed seed), the checker on the files as written.
  EXPECT_NEAR(hausdorff, totals.at("hausdorff").get<double>(), 0.02 * hausdorff);
  EXPECT_LE(hausdorff, 0.05);

  // Same labeling, remeshed without deformation: may fail the deviation check
  // (so its exit code is not asserted), but writes its result.json.
  const std::string direct = dir + "/direct";
  const std::string unrepaired = dir + "/unrepaired";
  // --small-parts 0: the small parts joined after deformation could differ between the two.
  const std::string common =
      " --directions 200 --restarts 2 --repair-rounds 0 --small-parts 0 " + std::string(c.args) + " --quiet";
  test::runCommand(exe + " segment '" + *path + "' -o '" + unrepaired + "'" + common, &log);
  test::runCommand(exe + " segment '" + *path + "' -o '" + direct + "'" + common + " --no-deform", &log);
  nlohmann::json unrepairedResult, directResult;
  std::ifstream(unrepaired + "/result.json") >> unrepairedResult;
  std::ifstream(direct + "/result.json") >> directResult;
  ASSERT_TRUE(unrepairedResult.contains("totals") && directResult.contains("totals")) << log;
  const double deformedHausdorff = unrepairedResult.at("totals").at("hausdorff").get<double>();
  const double directHausdorff = directResult.at("totals").at("hausdorff").get<double>();
  std::printf("  without repair: Hausdorff %.4f; without repair or deformation: %.4f\n", deformedHausdorff,
              directHausdorff);
  // 2% for the sampling: both numbers are sampled estimates of a maximum.
  EXPECT_LE(deformedHausdorff, 1.02 * directHausdorff);
  // Informational: parts the repair could not bring within its bound (a target; the checker's 5% is the limit).
  for (const nlohmann::json& part : result.at("parts"))
    if (part.at("hausdorff").get<double>() > result.at("parameters").at("max_part_deviation").get<double>())
      std::printf("  part %d still %.4f from its input after %d repair rounds\n", part.at("id").get<int>(),
                  part.at("hausdorff").get<double>(), totals.at("repair_rounds").get<int>());
}

// Small meshes only: together a few minutes on 2 cores.
INSTANTIATE_TEST_SUITE_P(Shared, RealMesh,
                         testing::Values(Case{"spot.ply", ""}, Case{"bimba.ply", ""}, Case{"spot.ply", "--shell"},
                                         Case{"fertility.ply", ""}, Case{"vaselion.ply", ""}),
                         [](const testing::TestParamInfo<Case>& info) {
                           std::string name = fs::path(info.param.mesh).stem().string();
                           if (std::string(info.param.args).find("shell") != std::string::npos) name += "_shell";
                           return name;
                         });

// Meshes from Debian's libcgal-demo data that no parameter was tuned on
// (issue 2: "on meshes none of us has tried"): each run passes the check.
// fandisk is a CAD model whose flat sides contain sampled directions up to a
// rounding residue (CheckC2.FacesVerticalUpToRoundOffOverlapNothing). About
// 30 s on 2 cores.
class CgalDemoMesh : public testing::TestWithParam<const char*> {};

TEST_P(CgalDemoMesh, SegmentedPartsPassTheCheck) {
  const auto path = test::cgalDemoMesh(GetParam());
  if (!path) GTEST_SKIP() << GetParam() << ": /usr/share/doc/libcgal-dev/data.tar.gz (libcgal-demo) not present";
  const std::string out = test::scratchDir(std::string("cgal_demo_") + fs::path(GetParam()).stem().string()) + "/out";
  std::string log;
  const int rc = test::runCommand(test::partingExecutable() + " segment '" + *path + "' -o '" + out +
                                      "' --directions 200 --restarts 2 --process surface --quiet",
                                  &log);
  ASSERT_EQ(rc, 0) << log;
  std::string checkOut;
  EXPECT_EQ(test::runCommand(test::partingExecutable() + " check '" + *path + "' '" + out + "'", &checkOut), 0)
      << checkOut;
  nlohmann::json result;
  std::ifstream(out + "/result.json") >> result;
  const nlohmann::json& totals = result.at("totals");
  std::printf("%s: %d parts along %d directions (%d small parts joined), Hausdorff %.4f\n", GetParam(),
              totals.at("parts").get<int>(), totals.at("labels_used").get<int>(),
              totals.at("small_parts_absorbed").get<int>(), totals.at("hausdorff").get<double>());
  EXPECT_LE(totals.at("hausdorff").get<double>(), 0.05);
}

INSTANTIATE_TEST_SUITE_P(Debian, CgalDemoMesh,
                         testing::Values("lion.off", "dino.off", "bull.off", "mannequin-devil.off",
                                         "ChineseDragon-10kv.off", "elephant.off", "cow.off", "fandisk.off"),
                         [](const testing::TestParamInfo<const char*>& info) {
                           std::string name = fs::path(info.param).stem().string();
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// The two of that data parting cannot segment say so in one line and write nothing.
TEST(CgalDemoMeshRefused, PigIsNonManifoldAndManHasKnifeEdges) {
  const auto pig = test::cgalDemoMesh("pig.stl"), man = test::cgalDemoMesh("man.off");
  if (!pig || !man) GTEST_SKIP() << "libcgal-demo's data.tar.gz not present";
  const std::string dir = test::scratchDir("cgal_demo_refused");
  std::string log;
  EXPECT_EQ(test::runCommand(test::partingExecutable() + " segment '" + *pig + "' -o '" + dir + "/pig' -q", &log), 2);
  EXPECT_NE(log.find("pig.stl: 421 non-manifold vertices"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir + "/pig"));
  // 64 edges whose faces face opposite ways: at gamma 0.01 no labeling without
  // forbidden seams is found, and the message says it is the mesh, not a constraint.
  EXPECT_EQ(test::runCommand(test::partingExecutable() + " segment '" + *man + "' -o '" + dir +
                                 "/man' -q --directions 200 --restarts 2 --gamma 0.01 --process surface",
                             &log),
            1);
  EXPECT_NE(log.find("man.off: the search found no labeling without forbidden seams"), std::string::npos) << log;
  EXPECT_EQ(log.find("relax the no-seam"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir + "/man"));
}

// Fertility's segmentation leaves parts of 1-11 faces where three labels meet
// (33 parts at 200 directions, 2 restarts); after deformation they join a
// neighbour (absorbSmallParts) and the result still passes the check, as
// close to its input as the absorption's bound allows.
TEST(RealMeshSmallParts, FertilitysSmallPartsJoinTheirNeighbours) {
  const auto path = test::sharedMesh("fertility.ply");
  if (!path) GTEST_SKIP() << "fertility.ply not found";
  const std::string dir = test::scratchDir("real_meshes_fertility_small_parts");
  const std::string exe = test::partingExecutable();
  const auto segment = [&](const std::string& out, const std::string& args) {
    std::string log;
    const int rc = test::runCommand(exe + " segment '" + *path + "' -o '" + out +
                                        "' --directions 200 --restarts 2 --process surface --quiet " + args,
                                    &log);
    EXPECT_EQ(rc, 0) << log;
    nlohmann::json result;
    std::ifstream(out + "/result.json") >> result;
    return result.at("totals");
  };
  const nlohmann::json kept = segment(dir + "/kept", "--small-parts 0");
  const nlohmann::json joined = segment(dir + "/joined", "");
  std::string checkOut;
  EXPECT_EQ(test::runCommand(exe + " check '" + *path + "' '" + dir + "/joined'", &checkOut), 0) << checkOut;
  const int absorbed = joined.at("small_parts_absorbed").get<int>();
  std::printf("fertility: %d parts as segmented, %d after %d small parts joined (%d faces); Hausdorff %.4f -> %.4f\n",
              kept.at("parts").get<int>(), joined.at("parts").get<int>(), absorbed,
              joined.at("small_part_faces_absorbed").get<int>(), kept.at("hausdorff").get<double>(),
              joined.at("hausdorff").get<double>());
  EXPECT_EQ(kept.at("small_parts_absorbed").get<int>(), 0);
  EXPECT_GT(absorbed, 0);
  EXPECT_LE(joined.at("parts").get<int>(), kept.at("parts").get<int>() - absorbed);
  // Each joined part ends within max(0.5%, its parts' own distance before); sampled, so 2% slack.
  EXPECT_LE(joined.at("hausdorff").get<double>(), 1.02 * std::max(0.005, kept.at("hausdorff").get<double>()));
}

// --clearance on a scan cut into many parts (fertility, 26 pieces): every
// piece is still a valid solid and every measured gap below the clearance is
// reported. The sweeps' cuts once left coincident vertices that crashed
// CGAL's corefinement here (the process died with SIGSEGV). About 30 s.
TEST(RealMeshMold, FertilityWithAClearanceGivesValidPiecesAndReportsEveryShortGap) {
  const auto path = test::sharedMesh("fertility.ply");
  if (!path) GTEST_SKIP() << "fertility.ply not found";
  const std::string out = test::scratchDir("real_meshes_fertility_clearance") + "/out";
  std::string log;
  const double clearance = 0.4;  // 0.2% of fertility's longest side
  const int rc = test::runCommand(test::partingExecutable() + " segment '" + *path + "' -o '" + out +
                                      "' --directions 200 --restarts 2 --clearance " + std::to_string(clearance) +
                                      " --quiet",
                                  &log);
  ASSERT_EQ(rc, 0) << log;
  nlohmann::json result;
  std::ifstream(out + "/result.json") >> result;
  int measured = 0, short_ = 0;
  for (const nlohmann::json& part : result.at("parts")) {
    const nlohmann::json& mold = part.at("mold");
    EXPECT_TRUE(mold.at("solid_check").at("ok").get<bool>()) << mold.at("solid_check").dump();
    if (mold.at("gap").is_null()) continue;
    ++measured;
    const bool below = mold.at("gap").get<double>() < 0.99 * clearance;
    short_ += below;
    EXPECT_EQ(below, mold.contains("clearance_problem")) << part.dump();
  }
  std::printf("fertility --clearance %.2f: %d gaps measured, %d below the clearance (reported)\n", clearance,
              measured, short_);
  EXPECT_GT(measured, 0);
}

}  // namespace
}  // namespace parting
