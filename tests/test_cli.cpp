// The `parting` executable as a user runs it: segment + check end to end, and
// every kind of bad input ending in one clear line, a non-zero exit and no
// output directory.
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
        BadCase{"lambda", "ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--lambda nan", "--lambda"}),
    [](const auto& info) { return info.param.name; });

TEST(Cli, SegmentThenCheckOnARealMesh) {
  const auto mesh = test::sharedMesh("spot.ply");
  if (!mesh) GTEST_SKIP() << "../shared/meshes/spot.ply not present";
  const std::string dir = test::scratchDir("cli_spot");
  std::string output;
  const int rc = test::runCommand(exe() + " segment '" + *mesh + "' -o '" + dir + "/out' --directions 200 --restarts 2 --quiet", &output);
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
  EXPECT_LE(parts, 10);
  EXPECT_LT(result.at("totals").at("hausdorff").get<double>(), 0.05);
}

TEST(Cli, CheckRejectsATamperedOutput) {
  const auto mesh = test::sharedMesh("spot.ply");
  if (!mesh) GTEST_SKIP() << "../shared/meshes/spot.ply not present";
  const std::string dir = test::scratchDir("cli_tamper");
  ASSERT_EQ(test::runCommand(exe() + " segment '" + *mesh + "' -o '" + dir + "/out' --directions 100 --restarts 1 --quiet"), 0);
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
  const std::string common = " segment -q --directions 100 --restarts 2 --seed 7 --threads ";
  ASSERT_EQ(test::runCommand(exe() + common + "1 -o '" + dir + "/a'"), 0);
  ASSERT_EQ(test::runCommand(exe() + common + "2 -o '" + dir + "/b'"), 0);
  std::ifstream a(dir + "/a/labels.txt"), b(dir + "/b/labels.txt");
  const std::string la((std::istreambuf_iterator<char>(a)), {}), lb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_FALSE(la.empty());
  EXPECT_EQ(la, lb);
}
