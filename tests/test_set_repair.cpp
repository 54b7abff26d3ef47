// The repair of candidate sets (core/set_repair): which entries a failing
// part's fold loses in the first round and in a later one, and how the faces
// that lost their label are relabelled. Small hand-made sets whose answer is
// known; the whole repair runs on real meshes in test_pipeline and slow/.
#include "core/set_repair.h"

#include <gtest/gtest.h>

#include <cmath>

namespace parting {
namespace {

CandidateSet makeSet(const Vec3& d, std::vector<int> faces, std::vector<uint8_t> flags) {
  CandidateSet s;
  s.direction = d.normalized();
  s.faces = std::move(faces);
  s.flags = std::move(flags);
  s.area = static_cast<double>(s.faces.size());
  return s;
}

bool contains(const CandidateSet& s, int f) { return std::binary_search(s.faces.begin(), s.faces.end(), f); }

// Four faces; the fold is face 1, flipped in labels 0 (the failing part's, +z),
// 1 (45 degrees away) and 2 (about 120 degrees away), front-facing in label 3.
struct Scene {
  std::vector<CandidateSet> sets;
  std::vector<double> areas = {1.0, 2.0, 3.0, 4.0};

  Scene() {
    sets.push_back(makeSet({0, 0, 1}, {0, 1, 2}, {0, kFlipped, 0}));
    sets.push_back(makeSet({1, 0, 1}, {0, 1}, {0, kFlipped}));
    sets.push_back(makeSet({1, 0, -0.58}, {1, 3}, {kFlipped, 0}));
    sets.push_back(makeSet({0, 1, 0}, {1, 2, 3}, {0, 0, 0}));
  }
};

TEST(SetRepair, TheFirstRoundTakesTheFoldOutOfTheSetsWithin60Degrees) {
  Scene scene;
  const std::vector<Part> parts = {{0, Vec3::UnitZ(), {0, 1, 2}}, {3, Vec3::UnitY(), {3}}};
  const std::vector<int> facePart = {0, 0, 0, 1};
  std::vector<char> takenBefore;
  const int64_t removed = removeFlippedEntries(scene.sets, parts, facePart, {0}, scene.areas, takenBefore);
  EXPECT_EQ(removed, 2);
  EXPECT_FALSE(contains(scene.sets[0], 1));
  EXPECT_FALSE(contains(scene.sets[1], 1));
  EXPECT_TRUE(contains(scene.sets[2], 1)) << "120 degrees away: kept in the first round";
  EXPECT_TRUE(contains(scene.sets[3], 1)) << "front-facing there: never taken";
  EXPECT_DOUBLE_EQ(scene.sets[0].area, 1.0 + 3.0);
  EXPECT_DOUBLE_EQ(scene.sets[1].area, 1.0);
  ASSERT_EQ(takenBefore.size(), 4u);
  EXPECT_EQ(takenBefore[1], 1);
  EXPECT_EQ(takenBefore[0] + takenBefore[2] + takenBefore[3], 0);
}

TEST(SetRepair, ATakenAgainFaceLeavesFlippedSetsInEveryDirection) {
  // The fold is flipped under +z (the failing label) and under -z (180
  // degrees away); it was taken before, so -z loses it too, while a face
  // taken for the first time keeps its far entry.
  std::vector<CandidateSet> sets = {makeSet({0, 0, 1}, {0, 1}, {kFlipped, kFlipped}),
                                    makeSet({0, 0, -1}, {0, 1}, {kFlipped, kFlipped}),
                                    makeSet({1, 0, 0}, {0, 1}, {0, 0})};
  const std::vector<double> areas = {1.0, 1.0};
  const std::vector<Part> parts = {{0, Vec3::UnitZ(), {0, 1}}};
  std::vector<char> takenBefore = {0, 1};
  const int64_t removed = removeFlippedEntries(sets, parts, {0, 0}, {0}, areas, takenBefore);
  EXPECT_EQ(removed, 3);
  EXPECT_FALSE(contains(sets[0], 0));
  EXPECT_TRUE(contains(sets[1], 0)) << "taken for the first time: the far set keeps it";
  EXPECT_FALSE(contains(sets[0], 1));
  EXPECT_FALSE(contains(sets[1], 1)) << "taken again: out of every set that flags it flipped";
  EXPECT_TRUE(contains(sets[2], 0));
  EXPECT_TRUE(contains(sets[2], 1));
  EXPECT_EQ(takenBefore, (std::vector<char>{1, 1}));
}

TEST(SetRepair, AFaceKeepsItsLastEntry) {
  // Face 0 is in flipped sets only: however often it is taken, one stays.
  std::vector<CandidateSet> sets = {makeSet({0, 0, 1}, {0}, {kFlipped}), makeSet({0, 0, -1}, {0}, {kFlipped})};
  const std::vector<Part> parts = {{0, Vec3::UnitZ(), {0}}};
  std::vector<char> takenBefore = {1};
  removeFlippedEntries(sets, parts, {0}, {0}, {1.0}, takenBefore);
  EXPECT_EQ(contains(sets[0], 0) + contains(sets[1], 0), 1);
}

TEST(SetRepair, RelabelledFacesPreferASeamFreeNeighbouringLabel) {
  // A strip of three triangles 0-1-2 (1 shares an edge with 0 and with 2).
  TriMesh mesh;
  mesh.V = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
  mesh.F = {{0, 1, 2}, {1, 3, 2}, {1, 4, 3}};
  const MeshTopology topo = buildTopology(mesh);
  // Face 1 lost label 0. Label 1 (face 2's) holds it without a flag; label 2
  // holds it flagged; label 3 holds it unflagged but no neighbour has it.
  const std::vector<CandidateSet> sets = {makeSet({0, 0, 1}, {0}, {0}), makeSet({0, 0, 1}, {1, 2}, {0, 0}),
                                          makeSet({0, 0, 1}, {0, 1}, {0, kFlipped}),
                                          makeSet({0, 0, 1}, {1}, {0})};
  EXPECT_EQ(relabelRemoved(topo, sets, {0, 0, 1}), (std::vector<int>{0, 1, 1}));
  // Without label 1 the unflagged label 3 beats label 2, flagged there though
  // face 0 has it.
  const std::vector<CandidateSet> noOne = {sets[0], makeSet({0, 0, 1}, {2}, {0}), sets[2], sets[3]};
  EXPECT_EQ(relabelRemoved(topo, noOne, {2, 0, 1}), (std::vector<int>{2, 3, 1}));
  // A labeling whose every face is in its set is returned as it is.
  EXPECT_EQ(relabelRemoved(topo, sets, {0, 1, 1}), (std::vector<int>{0, 1, 1}));
}

}  // namespace
}  // namespace parting
