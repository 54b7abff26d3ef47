// The `parting` executable as a user runs it: segment + check end to end, and
// every kind of bad input ending in one clear line, a non-zero exit and no
// output directory.
#include "core/mesh_io.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using namespace parting;

namespace {

std::string exe() { return "'" + test::partingExecutable() + "'"; }

void writeText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

struct BadCase {
  std::string name, fileName, content, args, expectInMessage;
};

}  // namespace

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, OneLineErrorNonZeroExitNoOutput) {
  const BadCase& c = GetParam();
  const std::string dir = test::scratchDir("bad_" + c.name);
  const std::string input = dir + "/" + c.fileName;
  if (!c.content.empty()) writeText(input, c.content);
  const std::string out = dir + "/out";
  std::string output;
  const std::string defaults = c.args.find("--directions") == std::string::npos ? " --directions 50 --restarts 1 " : " ";
  const int rc = test::runCommand(exe() + " segment '" + input + "' -o '" + out + "'" + defaults + c.args, &output);
  EXPECT_NE(rc, 0) << output;
  EXPECT_LT(rc, 128) << "crashed? " << output;
  EXPECT_FALSE(fs::exists(out)) << "output directory written despite the error";
  EXPECT_NE(output.find(c.expectInMessage), std::string::npos) << "message was: " << output;
  EXPECT_NE(output.find("parting: "), std::string::npos) << output;
  // One line of error (progress lines go before it and carry a timestamp).
  int errorLines = 0;
  for (size_t pos = 0; (pos = output.find("parting: ", pos)) != std::string::npos; ++pos) ++errorLines;
  EXPECT_EQ(errorLines, 1) << output;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(
        BadCase{"missing", "nothere.obj", "", "", "nothere.obj"},
        BadCase{"garbage", "garbage.ply", std::string("\x7f\x45\x4c\x46\x02\x01\x01garbage\x00\x01\x02", 17), "", "garbage.ply"},
        BadCase{"empty", "empty.obj", "# nothing\n", "", "empty.obj"},
        BadCase{"nan", "nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", "", "nan.obj"},
        BadCase{"index", "index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", "", "index.obj"},
        BadCase{"nonmanifold", "nm.obj",
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n", "", "non-manifold"},
        BadCase{"gamma", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--gamma -1", "--gamma"},
        BadCase{"directions", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--directions 0", "--directions"},
        BadCase{"volume", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--build-volume 1,2", "--build-volume"},
        BadCase{"constraints", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--constraints /nonexistent/c.json",
                "c.json"},
        BadCase{"unknownflag", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--frobnicate", "--frobnicate"},
        BadCase{"smallparts", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--small-parts 2", "--small-parts"},
        BadCase{"lambda", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--lambda nan", "--lambda"},
        BadCase{"toolradius", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--process mill --tool-radius -1",
                "--tool-radius"},
        BadCase{"toolradiusnan", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--process mill --tool-radius nan",
                "--tool-radius"},
        BadCase{"stepover", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--process mill --stepover 0", "--stepover"},
        BadCase{"feed", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--process mill --feed -5", "--feed"},
        BadCase{"wall", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--wall -1", "--wall"},
        BadCase{"ventradius", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--vent-radius 0", "--vent-radius"},
        BadCase{"clearance", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--clearance -0.2", "--clearance"},
        BadCase{"keyradius", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--key-radius inf", "--key-radius"},
        BadCase{"pourzero", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--pour-direction 0,0,0",
                "--pour-direction"},
        BadCase{"pourtext", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--pour-direction up", "--pour-direction"},
        BadCase{"overhang", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--process print --overhang-angle 95",
                "--overhang-angle"},
        BadCase{"process", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--process drill", "--process"},
        BadCase{"units", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--units furlong", "--units"}),
    [](const auto& info) { return info.param.name; });

TEST(Cli, SegmentThenCheckOnARealMesh) {
  const auto mesh = test::sharedMesh("spot.ply");
  if (!mesh) GTEST_SKIP() << "../shared/meshes/spot.ply not present";
  const std::string dir = test::scratchDir("cli_spot");
  std::string output;
  const int rc = test::runCommand(exe() + " segment '" + *mesh + "' -o '" + dir + "/out' --directions 200 --restarts 2 --quiet --process surface", &output);
  ASSERT_EQ(rc, 0) << output;
  for (const char* f : {"result.json", "labels.txt", "deformed.obj", "part_00.obj", "part_00.stl"})
    EXPECT_TRUE(fs::exists(dir + "/out/" + f)) << f;
  EXPECT_EQ(test::runCommand(exe() + " check '" + *mesh + "' '" + dir + "/out' --json > '" + dir + "/check.json'"), 0);
  std::ifstream in(dir + "/check.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_TRUE(report.at("ok").get<bool>());
  std::ifstream rin(dir + "/out/result.json");
  const nlohmann::json result = nlohmann::json::parse(rin);
  const int parts = result.at("totals").at("parts").get<int>();
  EXPECT_GE(parts, 2);
  // Seeds 1-5 at these settings give 7-12 parts (search noise: the label order
  // decides, Sec 5.2), before and after leaving dominated labels out.
  EXPECT_LE(parts, 12);
  EXPECT_LT(result.at("totals").at("hausdorff").get<double>(), 0.05);
}

// --process mill end to end on a real mesh: every listed file exists, each
// solid passed its check at write time and again in `parting check` (which
// segment runs), the G-code is gouge-free there, and scene.glb opens.
TEST(Cli, MillProcessOnARealMesh) {
  const auto mesh = test::sharedMesh("spot.ply");
  if (!mesh) GTEST_SKIP() << "../shared/meshes/spot.ply not present";
  const std::string dir = test::scratchDir("cli_mill");
  std::string output;
  const int rc = test::runCommand(exe() + " segment '" + *mesh + "' -o '" + dir +
                                      "/out' --directions 200 --restarts 2 --process mill --units mm --tool-radius 0.03",
                                  &output);
  ASSERT_EQ(rc, 0) << output;
  EXPECT_NE(output.find("unreachable"), std::string::npos) << output;
  std::ifstream in(dir + "/out/result.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  EXPECT_EQ(result["process"], "mill");
  EXPECT_EQ(result["length_unit"], "mm");
  EXPECT_TRUE(result["timings"].contains("mill"));
  EXPECT_DOUBLE_EQ(result["mill"]["tool_radius"].get<double>(), 0.03);
  // scene.glb holds every part and every solid (read back with core's glTF reader).
  int sceneFaces = 0;
  for (const auto& part : result["parts"]) {
    sceneFaces += part["faces"].get<int>();
    sceneFaces += parting::readTriangles(dir + "/out/" + part["mill"]["solid_obj"].get<std::string>()).numFaces();
  }
  EXPECT_EQ(parting::readTriangles(dir + "/out/scene.glb").numFaces(), sceneFaces);
  EXPECT_TRUE(fs::exists(dir + "/out/unreachable.json"));
  for (const auto& part : result["parts"]) {
    const auto& mill = part["mill"];
    for (const char* key : {"solid", "solid_obj", "gcode", "heightmap", "heightmap_json"})
      EXPECT_TRUE(fs::exists(dir + "/out/" + mill[key].get<std::string>())) << key;
    EXPECT_TRUE(mill["solid_check"]["ok"].get<bool>()) << mill["solid_check"]["problem"];
    EXPECT_GE(mill["unreachable_fraction"].get<double>(), 0.0);
    EXPECT_LE(mill["unreachable_fraction"].get<double>(), 1.0);
    std::ifstream g(dir + "/out/" + mill["gcode"].get<std::string>());
    std::string first;
    std::getline(g, first);
    EXPECT_EQ(first.rfind("; parting mill", 0), 0u) << first;
  }
  ASSERT_EQ(test::runCommand(exe() + " check '" + *mesh + "' '" + dir + "/out' --json > '" + dir + "/check.json'"), 0);
  std::ifstream c(dir + "/check.json");
  const nlohmann::json check = nlohmann::json::parse(c);
  int millItems = 0;
  for (const auto& part : check["parts"])
    for (const auto& item : part["items"])
      if (item["name"] == "solid" || item["name"] == "gcode") {
        ++millItems;
        EXPECT_TRUE(item["ok"].get<bool>()) << item;
      }
  EXPECT_EQ(millItems, 2 * static_cast<int>(result["parts"].size()));

  // Tampering with a G-code file (the tool plunged 1 unit into the part) is caught.
  const std::string gcode = dir + "/out/" + result["parts"][0]["mill"]["gcode"].get<std::string>();
  std::ofstream(gcode, std::ios::app) << "G1 X0.2 Y0.2 Z-1\n";
  EXPECT_EQ(test::runCommand(exe() + " check '" + *mesh + "' '" + dir + "/out' > /dev/null"), 1);
}

// --process mold (the default) end to end on a real mesh: a checked solid
// per part, the removal verdict in result.json, re-derived by `parting check`
// from the files, which catches a result.json that claims otherwise.
TEST(Cli, MoldProcessOnARealMesh) {
  const auto mesh = test::sharedMesh("spot.ply");
  if (!mesh) GTEST_SKIP() << "../shared/meshes/spot.ply not present";
  const std::string dir = test::scratchDir("cli_mold");
  std::string output;
  const int rc = test::runCommand(exe() + " segment '" + *mesh + "' -o '" + dir + "/out' --directions 200 --restarts 2",
                                  &output);
  ASSERT_EQ(rc, 0) << output;
  EXPECT_NE(output.find("parting: mold_00:"), std::string::npos) << output;
  std::ifstream in(dir + "/out/result.json");
  nlohmann::json result = nlohmann::json::parse(in);
  EXPECT_EQ(result["process"], "mold");
  const nlohmann::json& removal = result["mold"]["removability"];
  ASSERT_TRUE(removal["removable"].is_boolean());
  // Every piece comes off or is listed as stuck, and the removal order is a permutation of what came off.
  EXPECT_EQ(removal["order"].size() + removal["stuck"].size(), result["parts"].size());
  int sceneFaces = 0;
  for (const auto& part : result["parts"]) {
    const auto& mold = part["mold"];
    EXPECT_TRUE(mold["solid_check"]["ok"].get<bool>()) << mold["solid_check"]["problem"];
    EXPECT_TRUE(fs::exists(dir + "/out/" + mold["solid"].get<std::string>()));
    sceneFaces += part["faces"].get<int>();
    sceneFaces += parting::readTriangles(dir + "/out/" + mold["solid_obj"].get<std::string>()).numFaces();
  }
  EXPECT_EQ(parting::readTriangles(dir + "/out/scene.glb").numFaces(), sceneFaces);
  ASSERT_EQ(test::runCommand(exe() + " check '" + *mesh + "' '" + dir + "/out' --json > '" + dir + "/check.json'"), 0);
  std::ifstream c(dir + "/check.json");
  const nlohmann::json check = nlohmann::json::parse(c);
  bool removalItem = false, keysItem = false, ventsItem = false;
  for (const auto& item : check["global"]) {
    if (item["name"] == "removal") removalItem = item["ok"].get<bool>();
    if (item["name"] == "keys") keysItem = item["ok"].get<bool>();
    if (item["name"] == "vents") ventsItem = item["ok"].get<bool>();
  }
  EXPECT_TRUE(removalItem) << check["global"];
  EXPECT_TRUE(keysItem) << check["global"];
  EXPECT_TRUE(ventsItem) << check["global"];
  // Registration keys (on by default) on spot at this seed: made, and the pieces still come apart.
  EXPECT_TRUE(result["mold"]["keys"]["enabled"].get<bool>());
  EXPECT_GE(result["mold"]["keys"]["made"].size(), 1u) << result["mold"]["keys"];
  EXPECT_NE(output.find("registration key"), std::string::npos) << output;

  // A result.json claiming the opposite verdict fails the check.
  result["mold"]["removability"]["removable"] = !removal["removable"].get<bool>();
  std::ofstream(dir + "/out/result.json") << result.dump(2);
  std::string lie;
  EXPECT_EQ(test::runCommand(exe() + " check '" + *mesh + "' '" + dir + "/out'", &lie), 1);
  EXPECT_NE(lie.find("removal"), std::string::npos) << lie;
}

// --require-removable on a scan whose first mold does not come apart (two
// pieces of bimba at 200 directions are blocked by the cast): barring their
// directions yields one that does, and the run says how many rounds it took.
TEST(Cli, PrintProcessOnARealMeshTellsTheTruth) {
  // Sec 8.5 on a scan: every part keeps Eq. 17 along its direction, every
  // support figure in result.json is what the written piece needs, and every
  // piece is a valid solid (one of spot's seams is far from flat: its piece
  // is closed by an inward copy of the part). A piece that is not would be
  // named in the summary and fail the run with exit 1.
  const auto mesh = test::sharedMesh("spot.ply");
  if (!mesh) GTEST_SKIP() << "../shared/meshes/spot.ply not present";
  const std::string dir = test::scratchDir("cli_print");
  std::string output;
  const int rc = test::runCommand(
      exe() + " segment '" + *mesh + "' -o '" + dir + "/out' --process print --directions 100 --restarts 1", &output);
  ASSERT_TRUE(rc == 0 || rc == 1) << output;
  EXPECT_NE(output.find("parting: print_00:"), std::string::npos) << output;
  std::ifstream in(dir + "/out/result.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  EXPECT_EQ(result["process"], "print");
  bool allSolid = true;
  for (const auto& part : result["parts"]) {
    const auto& print = part["print"];
    ASSERT_TRUE(print.is_object());
    EXPECT_TRUE(fs::exists(dir + "/out/" + print["solid"].get<std::string>()));
    allSolid = allSolid && print["solid_check"]["ok"].get<bool>();
  }
  EXPECT_EQ(rc == 0, allSolid) << output;
  EXPECT_TRUE(allSolid) << output;
  if (!allSolid) EXPECT_NE(output.find("SOLID CHECK FAILED"), std::string::npos) << output;
  test::runCommand(exe() + " check '" + *mesh + "' '" + dir + "/out' --json > '" + dir + "/check.json'");
  std::ifstream c(dir + "/check.json");
  const nlohmann::json check = nlohmann::json::parse(c);
  for (const auto& part : check["parts"])
    for (const auto& item : part["items"])
      if (item["name"] == "C1" || item["name"] == "support" || item["name"] == "connected")
        EXPECT_TRUE(item["ok"].get<bool>()) << part["id"] << " " << item["name"] << ": " << item["detail"];
}

TEST(Cli, PrintProcessPassesTheCheckOnRockerArm) {
  // A closed scan whose seams the clipping closes well: every piece a valid
  // solid, the run exits 0 and `parting check` passes.
  const auto mesh = test::sharedMesh("rocker-arm.ply");
  if (!mesh) GTEST_SKIP() << "../shared/meshes/rocker-arm.ply not present";
  const std::string dir = test::scratchDir("cli_print_rocker");
  std::string output;
  ASSERT_EQ(test::runCommand(exe() + " segment '" + *mesh + "' -o '" + dir +
                                 "/out' --process print --directions 200 --restarts 2", &output),
            0)
      << output;
  EXPECT_NE(output.find("check passed"), std::string::npos) << output;
  std::ifstream in(dir + "/out/result.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  EXPECT_TRUE(result["print"]["solids_ok"].get<bool>());
  for (const auto& part : result["parts"])
    EXPECT_NE(part["print"]["method"].get<std::string>().find("clipped"), std::string::npos) << part["print"];
}

TEST(Cli, RequireRemovableFindsAMoldThatComesApart) {
  const auto mesh = test::sharedMesh("bimba.ply");
  if (!mesh) GTEST_SKIP() << "../shared/meshes/bimba.ply not present";
  const std::string dir = test::scratchDir("cli_removable");
  std::string output;
  const int rc = test::runCommand(exe() + " segment '" + *mesh + "' -o '" + dir +
                                      "/out' --directions 100 --restarts 2 --require-removable",
                                  &output);
  ASSERT_EQ(rc, 0) << output;
  std::ifstream in(dir + "/out/result.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  EXPECT_TRUE(result["mold"]["removability"]["removable"].get<bool>()) << result["mold"]["removability"];
  EXPECT_GE(result["totals"]["removable_rounds"].get<int>(), 1) << "the first mold already came apart: the test "
                                                                   "no longer exercises the rounds";
  EXPECT_NE(output.find("come off in the order"), std::string::npos) << output;
}

TEST(Cli, CheckRejectsATamperedOutput) {
  const auto mesh = test::sharedMesh("spot.ply");
  if (!mesh) GTEST_SKIP() << "../shared/meshes/spot.ply not present";
  const std::string dir = test::scratchDir("cli_tamper");
  ASSERT_EQ(test::runCommand(exe() + " segment '" + *mesh + "' -o '" + dir + "/out' --directions 100 --restarts 1 --quiet --process surface"), 0);
  // Drop the last label line: labels.txt no longer covers the input.
  std::ifstream in(dir + "/out/labels.txt");
  std::string all((std::istreambuf_iterator<char>(in)), {});
  in.close();
  all.erase(all.rfind('\n', all.size() - 2) + 1);
  writeText(dir + "/out/labels.txt", all);
  std::string output;
  EXPECT_NE(test::runCommand(exe() + " check '" + *mesh + "' '" + dir + "/out'", &output), 0) << output;
  EXPECT_NE(output.find("labels"), std::string::npos) << output;
}

TEST(Cli, SameSeedSameLabels) {
  const std::string dir = test::scratchDir("cli_seed");
  const std::string common = " segment -q --process surface --directions 100 --restarts 2 --seed 7 --threads ";
  ASSERT_EQ(test::runCommand(exe() + common + "1 -o '" + dir + "/a'"), 0);
  ASSERT_EQ(test::runCommand(exe() + common + "2 -o '" + dir + "/b'"), 0);
  std::ifstream a(dir + "/a/labels.txt"), b(dir + "/b/labels.txt");
  const std::string la((std::istreambuf_iterator<char>(a)), {}), lb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_FALSE(la.empty());
  EXPECT_EQ(la, lb);
}

TEST(Cli, PartsFartherThanMaxDeviationAreNamed) {
  // With no repair allowed, a bound no deformed part can meet must be reported
  // (the output is still written and passes the check's own 5% bound).
  const std::string dir = test::scratchDir("cli_deviation");
  const std::string common = " segment --process surface --directions 100 --restarts 1 --repair-rounds 0 -o '" + dir;
  std::string output;
  ASSERT_EQ(test::runCommand(exe() + common + "/tight' --max-deviation 1e-6 2>&1", &output), 0) << output;
  EXPECT_NE(output.find("farther from the input than --max-deviation 0.0001% after 0 repair rounds (worst: part "),
            std::string::npos)
      << output;
  ASSERT_EQ(test::runCommand(exe() + common + "/loose' --max-deviation 0.5 2>&1", &output), 0) << output;
  EXPECT_EQ(output.find("--max-deviation"), std::string::npos) << output;
}

TEST(Cli, CtrlCCancelsCleanlyWithoutOutput) {
  // A user interrupting a long run gets exit 130 and neither OUT nor a
  // half-written temporary directory.
  const std::string dir = test::scratchDir("cli_cancel");
  const std::string out = dir + "/out";
  const std::string run = exe() + " segment --directions 2000 --restarts 50 -o '" + out + "'";
  std::string output;
  const int rc = test::runCommand("sh -c \"" + run + " & pid=\\$!; sleep 1.5; kill -INT \\$pid; wait \\$pid; exit \\$?\"",
                                  &output);
  EXPECT_EQ(rc, 130) << output;
  EXPECT_NE(output.find("cancelled"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << entry.path();
}

TEST(Cli, RerunReplacesTheOutputDirectoryWhole) {
  const std::string dir = test::scratchDir("cli_replace");
  const std::string out = dir + "/out";
  ASSERT_EQ(test::runCommand(exe() + " segment -q --process surface --directions 60 --restarts 1 -o '" + out + "'"), 0);
  writeText(out + "/stale.txt", "from an earlier run");
  ASSERT_EQ(test::runCommand(exe() + " segment -q --process surface --directions 60 --restarts 1 -o '" + out + "'"), 0);
  EXPECT_TRUE(fs::exists(out + "/result.json"));
  EXPECT_FALSE(fs::exists(out + "/stale.txt")) << "the old directory must be replaced, not merged";
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(entry.path().filename(), "out");
  }
  EXPECT_EQ(entries, 1);
  // An output path that is a file is refused, and the file is left alone.
  writeText(dir + "/file", "keep me");
  std::string output;
  EXPECT_NE(test::runCommand(exe() + " segment -q --process surface --directions 60 --restarts 1 -o '" + dir + "/file'", &output), 0);
  std::ifstream kept(dir + "/file");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(kept)), {}), "keep me") << output;
  EXPECT_NE(output.find("not a directory"), std::string::npos) << output;
  // So is a directory of the user's that no earlier run wrote (think `-o ~`).
  fs::create_directories(dir + "/mine");
  writeText(dir + "/mine/notes.txt", "precious");
  EXPECT_EQ(test::runCommand(exe() + " segment -q --process surface --directions 60 --restarts 1 -o '" + dir + "/mine'", &output), 2);
  EXPECT_TRUE(fs::exists(dir + "/mine/notes.txt")) << output;
  EXPECT_NE(output.find("not a parting output directory"), std::string::npos) << output;
}

TEST(Cli, DumpedProblemSolvesToTheSameEnergy) {
  // --dump-mrf writes exactly the problem segment solves: bench --mrf with the
  // same seed and one run must reach the energy result.json reports.
  const std::string dir = test::scratchDir("cli_mrf");
  const std::string mrf = dir + "/problem.mrf";
  ASSERT_EQ(test::runCommand(exe() + " segment -q --process surface --directions 80 --restarts 1 --seed 3 --threads 1 --dump-mrf '" +
                             mrf + "' -o '" + dir + "/out'"),
            0);
  std::ifstream in(dir + "/out/result.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  const double energy = result["totals"]["energy"].get<double>();
  std::string output;
  ASSERT_EQ(test::runCommand(exe() + " bench --mrf '" + mrf + "' --seed 3 --threads 1 --repeats 1", &output), 0) << output;
  const size_t at = output.find("E = ");
  ASSERT_NE(at, std::string::npos) << output;
  const double solved = std::stod(output.substr(at + 4));
  EXPECT_NEAR(solved, energy, 1e-6 * energy) << output;
  EXPECT_NE(output.find("(hard 0)"), std::string::npos) << output;
}
