// User constraint files (Sec 5.3's painted "no seam" / "no deformation" masks):
// the JSON round-trips, and every malformed file fails naming the file and the problem.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "core/constraints.h"
#include "core/errors.h"
#include "tests/support.h"

using namespace parting;
namespace fs = std::filesystem;

namespace {

void writeText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

nlohmann::json validJson() {
  return {
      {"format", "parting-constraints"}, {"version", 1}, {"faces", 10}, {"no_seam", {3, 4, 5}}, {"no_deform", {9, 0}}};
}

void expectInputError(const std::function<void()>& load, const std::vector<std::string>& words) {
  try {
    load();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& w : words)
      EXPECT_NE(message.find(w), std::string::npos) << "'" << w << "' not in: " << message;
  }
}

UserConstraints sample(int faces) {
  UserConstraints c;
  c.resize(faces);
  for (int f = 0; f < faces; f += 7) c.noSeam[f] = 1;
  for (int f = 3; f < faces; f += 11) c.noDeform[f] = 1;
  return c;
}

}  // namespace

TEST(Constraints, EmptyAndResize) {
  UserConstraints c;
  EXPECT_TRUE(c.empty());
  c.resize(5);
  EXPECT_EQ(c.noSeam.size(), 5u);
  EXPECT_EQ(c.noDeform.size(), 5u);
  EXPECT_TRUE(c.empty());  // all-zero masks constrain nothing
  c.noDeform[4] = 1;
  EXPECT_FALSE(c.empty());
  c.resize(8);
  EXPECT_EQ(c.noDeform[4], 1);
  EXPECT_EQ(c.noDeform[7], 0);
}

TEST(Constraints, JsonKnownAnswer) {
  const UserConstraints c = constraintsFromJson(validJson(), 10, "mem");
  const std::vector<uint8_t> seam = {0, 0, 0, 1, 1, 1, 0, 0, 0, 0}, deform = {1, 0, 0, 0, 0, 0, 0, 0, 0, 1};
  EXPECT_EQ(c.noSeam, seam);
  EXPECT_EQ(c.noDeform, deform);
  const nlohmann::json j = constraintsToJson(c);
  EXPECT_EQ(j["format"], "parting-constraints");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["faces"], 10);
  EXPECT_EQ(j["no_seam"], nlohmann::json({3, 4, 5}));
  EXPECT_EQ(j["no_deform"], nlohmann::json({0, 9}));  // written sorted
}

TEST(Constraints, MissingListsAreEmpty) {
  nlohmann::json j = validJson();
  j.erase("no_seam");
  j.erase("no_deform");
  const UserConstraints c = constraintsFromJson(j, 10, "mem");
  EXPECT_EQ(c.noSeam.size(), 10u);
  EXPECT_TRUE(c.empty());
}

TEST(Constraints, FileRoundTripIsAtomic) {
  const std::string dir = test::scratchDir("ConstraintsRoundTrip");
  const std::string path = dir + "/c.json";
  const UserConstraints c = sample(1000);
  saveConstraints(path, c);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const UserConstraints back = loadConstraints(path, 1000);
  EXPECT_EQ(back.noSeam, c.noSeam);
  EXPECT_EQ(back.noDeform, c.noDeform);
  // Overwriting replaces the file whole.
  saveConstraints(path, UserConstraints{std::vector<uint8_t>(1000, 0), std::vector<uint8_t>(1000, 0)});
  EXPECT_TRUE(loadConstraints(path, 1000).empty());
  expectInputError([&] { saveConstraints(dir + "/missing/c.json", c); }, {"missing/c.json"});
}

TEST(Constraints, MalformedContentNamesTheProblem) {
  const auto bad = [](const std::function<void(nlohmann::json&)>& edit, const std::vector<std::string>& words) {
    nlohmann::json j = validJson();
    edit(j);
    std::vector<std::string> all = {"src.json"};
    all.insert(all.end(), words.begin(), words.end());
    expectInputError([&] { constraintsFromJson(j, 10, "src.json"); }, all);
  };
  bad([](nlohmann::json& j) { j = nlohmann::json::array({1, 2}); }, {"JSON object"});
  bad([](nlohmann::json& j) { j.erase("format"); }, {"format"});
  bad([](nlohmann::json& j) { j["format"] = "parting-session"; }, {"format"});
  bad([](nlohmann::json& j) { j["version"] = 2; }, {"version 2"});
  bad([](nlohmann::json& j) { j.erase("faces"); }, {"faces"});
  bad([](nlohmann::json& j) { j["faces"] = 11; }, {"11 faces", "10"});
  bad([](nlohmann::json& j) { j["faces"] = "10"; }, {"faces"});
  bad([](nlohmann::json& j) { j["no_seam"] = 3; }, {"no_seam", "array"});
  bad([](nlohmann::json& j) { j["no_seam"] = {1, 10}; }, {"no_seam", "[1] = 10", "out of range"});
  bad([](nlohmann::json& j) { j["no_deform"] = {-1}; }, {"no_deform", "-1", "out of range"});
  bad([](nlohmann::json& j) { j["no_deform"] = {1.5}; }, {"no_deform", "[0]", "not an integer", "1.5"});
  bad([](nlohmann::json& j) { j["no_seam"] = {2, "3"}; }, {"no_seam", "[1]", "not an integer"});
  bad([](nlohmann::json& j) { j["no_seam"] = {true}; }, {"not an integer"});
  bad([](nlohmann::json& j) { j["no_seam"] = {18446744073709551615ull}; }, {"out of range"});
}

TEST(Constraints, BadFilesNameTheFile) {
  const std::string dir = test::scratchDir("ConstraintsBadFiles");
  expectInputError([&] { loadConstraints(dir + "/none.json", 10); }, {"none.json", "not found"});
  writeText(dir + "/broken.json", "{\"format\": \"parting-constraints\", \"faces\": 10, \"no_seam\": [1, 2");
  expectInputError([&] { loadConstraints(dir + "/broken.json", 10); }, {"broken.json", "malformed JSON", "byte "});
  writeText(dir + "/empty.json", "");
  expectInputError([&] { loadConstraints(dir + "/empty.json", 10); }, {"empty.json", "malformed JSON"});
  writeText(dir + "/count.json", validJson().dump());
  expectInputError([&] { loadConstraints(dir + "/count.json", 12); }, {"count.json", "12"});
  EXPECT_EQ(loadConstraints(dir + "/count.json", 10).noSeam[4], 1);
}
