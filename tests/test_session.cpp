// Session files (core/session.h): round trip of every field, relative mesh
// paths, and one-line errors for malformed content.
#include "core/errors.h"
#include "core/session.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <fstream>

namespace parting {
namespace {

Session sampleSession() {
  Session s;
  s.meshPath = "meshes/sphere.obj";
  s.faces = 6;
  s.options.gamma = 0.01;
  s.options.lambda = 250.0;
  s.options.directions = 123;
  s.options.refineDirections = false;
  s.options.restarts = 3;
  s.options.seed = 77;
  s.options.shell = false;
  s.options.buildVolume = Vec3(10, 20, 30);
  s.options.arapIterations = 4;
  s.options.deform = false;
  s.options.smallPartShare = 0.002;
  s.options.mold.wall = 2.5;
  s.options.mold.clearance = 0.2;
  s.constraints.resize(6);
  s.constraints.noSeam[1] = s.constraints.noSeam[2] = 1;
  s.constraints.noDeform[5] = 1;
  s.labels = {0, 0, 1, 1, 2, 0};
  s.labelDirections = {Vec3::UnitZ(), -Vec3::UnitZ(), Vec3(0.6, 0.8, 0)};
  s.view = {{"camera", {{"distance", 4.5}}}, {"wireframe", true}};
  return s;
}

TEST(Session, RoundTripKeepsEveryField) {
  const Session s = sampleSession();
  const std::string path = test::scratchDir("session_roundtrip") + "/s.json";
  saveSession(path, s);
  const Session r = loadSession(path);
  EXPECT_EQ(r.meshPath, s.meshPath);
  EXPECT_EQ(r.faces, 6);
  EXPECT_EQ(r.options.gamma, 0.01);
  EXPECT_EQ(r.options.lambda, 250.0);
  EXPECT_EQ(r.options.directions, 123);
  EXPECT_FALSE(r.options.refineDirections);
  EXPECT_EQ(r.options.restarts, 3);
  EXPECT_EQ(r.options.smallPartShare, 0.002);
  EXPECT_EQ(r.options.seed, 77u);
  EXPECT_FALSE(r.options.shell);
  ASSERT_TRUE(r.options.buildVolume);
  EXPECT_EQ(*r.options.buildVolume, Vec3(10, 20, 30));
  EXPECT_EQ(r.options.arapIterations, 4);
  EXPECT_FALSE(r.options.deform);
  EXPECT_EQ(r.options.mold.wall, 2.5);
  EXPECT_EQ(r.options.mold.clearance, 0.2);
  EXPECT_FALSE(r.options.mold.keyRadius) << "unset stays unset";
  EXPECT_EQ(r.constraints.noSeam, s.constraints.noSeam);
  EXPECT_EQ(r.constraints.noDeform, s.constraints.noDeform);
  EXPECT_EQ(r.labels, s.labels);
  ASSERT_EQ(r.labelDirections.size(), 3u);
  EXPECT_EQ(r.labelDirections[2], Vec3(0.6, 0.8, 0));
  EXPECT_EQ(r.view, s.view);
}

TEST(Session, DefaultsAndNoBuildVolume) {
  Session s;
  s.faces = 2;
  const Session r = sessionFromJson(sessionToJson(s), "mem");
  EXPECT_FALSE(r.options.buildVolume);
  EXPECT_EQ(r.options.gamma, PipelineOptions{}.gamma);
  EXPECT_TRUE(r.labels.empty());
  EXPECT_TRUE(r.constraints.noSeam.empty());
}

TEST(Session, MalformedContentIsAnInputErrorNamingTheFile) {
  auto expectError = [](nlohmann::json j, const std::string& fragment) {
    try {
      sessionFromJson(j, "bad.json");
      ADD_FAILURE() << "accepted: " << j.dump();
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("bad.json: ", 0), 0u) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  nlohmann::json good = sessionToJson(sampleSession());
  expectError(nlohmann::json::array(), "not a parting session");
  nlohmann::json j = good;
  j["format"] = "something";
  expectError(j, "not a parting session");
  j = good;
  j["labels"] = {0, 1};
  expectError(j, "labels for");
  j = good;
  j["labels"] = {0, 0, 1, 1, 9, 0};
  expectError(j, "out of range");
  j = good;
  j["options"]["gamma"] = "big";
  expectError(j, "gamma");
  j = good;
  j["options"]["directions"] = 0;
  expectError(j, "--directions must be in");
  j = good;
  j["label_directions"][0] = {1, 2};
  expectError(j, "three numbers");
  EXPECT_THROW(loadSession(test::scratchDir("session_missing") + "/none.json"), InputError);
  const std::string garbage = test::scratchDir("session_garbage") + "/g.json";
  std::ofstream(garbage) << "{ not json";
  EXPECT_THROW(loadSession(garbage), InputError);
}

TEST(Session, MeshPathsResolveAgainstTheSessionFile) {
  EXPECT_EQ(resolveMeshPath("/a/b/session.json", "m.ply"), "/a/b/m.ply");
  EXPECT_EQ(resolveMeshPath("/a/b/session.json", "../m.ply"), "/a/m.ply");
  EXPECT_EQ(resolveMeshPath("/a/b/session.json", "/c/m.ply"), "/c/m.ply");
  EXPECT_EQ(resolveMeshPath("/a/b/session.json", ""), "");
  const std::string dir = test::scratchDir("session_detect");
  std::ofstream(dir + "/mesh.obj") << "v 0 0 0\n";
  EXPECT_FALSE(isSessionFile(dir + "/mesh.obj"));
  EXPECT_TRUE(isSessionFile(dir + "/x.json"));
}

}  // namespace
}  // namespace parting
