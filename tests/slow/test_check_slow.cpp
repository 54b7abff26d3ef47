// `parting check` at the target size (Sec 8: 400k-face meshes): the whole
// directory check must take a few seconds. Prints the timings it measures.
#include "core/check.h"

#include "core/mesh_io.h"
#include "tests/support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <unordered_map>

namespace parting {
namespace {

namespace fs = std::filesystem;

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TriMesh subMesh(const TriMesh& m, const std::vector<int>& faces) {
  TriMesh out;
  std::unordered_map<int, int> index;
  for (int f : faces) {
    Face t;
    for (int k = 0; k < 3; ++k) {
      auto [it, isNew] = index.emplace(m.F[f][k], out.numVertices());
      if (isNew) out.V.push_back(m.V[m.F[f][k]]);
      t[k] = it->second;
    }
    out.F.push_back(t);
  }
  return out;
}

// Writes an output directory whose part p holds the faces labelled p, along directions[p].
std::string writeOutput(const std::string& name, const TriMesh& mesh, const std::vector<int>& labels,
                        const std::vector<Vec3>& directions, std::string* inputPath) {
  const fs::path root = test::scratchDir("check_slow_" + name), dir = root / "out";
  fs::create_directories(dir);
  *inputPath = (root / "input.obj").string();
  test::writeMeshFile(*inputPath, mesh);
  test::writeMeshFile((dir / "deformed.obj").string(), mesh);
  std::vector<std::vector<int>> faces(directions.size());
  for (int f = 0; f < mesh.numFaces(); ++f) faces[labels[f]].push_back(f);
  nlohmann::json parts = nlohmann::json::array();
  for (size_t p = 0; p < directions.size(); ++p) {
    const std::string file = "part_" + std::to_string(p) + ".obj";
    test::writeMeshFile((dir / file).string(), subMesh(mesh, faces[p]));
    parts.push_back({{"id", p}, {"direction", {directions[p].x(), directions[p].y(), directions[p].z()}},
                     {"faces", faces[p].size()}, {"file", file}});
  }
  const nlohmann::json result = {{"format", "parting-result"},
                                 {"version", 1},
                                 {"input", {{"path", *inputPath}, {"triangles", mesh.numFaces()}}},
                                 {"parameters", {{"shell", true}, {"build_volume", {10, 10, 10}}}},
                                 {"parts", parts}};
  std::ofstream((dir / "result.json").string()) << result.dump(2);
  std::ofstream labelsFile((dir / "labels.txt").string());
  for (int l : labels) labelsFile << l << '\n';
  return dir.string();
}

// Runs the check with a progress callback that prints when each stage starts.
CheckReport timedCheck(const std::string& input, const std::string& dir, const char* what) {
  const auto start = std::chrono::steady_clock::now();
  std::mutex mutex;
  std::string lastStage;
  Progress progress;
  progress.onReport = [&](const std::string& stage, double) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (stage != lastStage) std::printf("  %-16s from %.3f s\n", stage.c_str(), secondsSince(start));
    lastStage = stage;
  };
  const CheckReport report = checkOutputDirectory(input, dir, {}, progress);
  std::printf("%s: check %.3f s, %d problems\n", what, secondsSince(start), report.problems());
  return report;
}

TEST(CheckSlow, Sphere400kSplitAtTheEquator) {
  const TriMesh sphere = test::makeSphere(401, 500);
  ASSERT_EQ(sphere.numFaces(), 400000);
  std::vector<int> labels(sphere.numFaces());
  for (int f = 0; f < sphere.numFaces(); ++f)
    labels[f] = (sphere.V[sphere.F[f][0]] + sphere.V[sphere.F[f][1]] + sphere.V[sphere.F[f][2]]).z() > 0 ? 0 : 1;
  std::string input;
  const std::string dir = writeOutput("sphere400k", sphere, labels, {Vec3::UnitZ(), -Vec3::UnitZ()}, &input);
  auto start = std::chrono::steady_clock::now();
  const TriMesh deformed = readTriangles(dir + "/deformed.obj");
  std::printf("readTriangles(deformed.obj, 400k faces): %.3f s\n", secondsSince(start));
  start = std::chrono::steady_clock::now();
  const double h = hausdorffDistance(deformed, sphere, 200000);
  std::printf("hausdorffDistance(400k, 400k, 200000 samples): %.3f s\n", secondsSince(start));
  EXPECT_LE(h, 1e-12);
  const CheckReport report = timedCheck(input, dir, "sphere 400k");
  EXPECT_TRUE(report.ok) << report.toTable();
}

TEST(CheckSlow, IgeaUpDownComponents) {
  const auto path = test::sharedMesh("igea.ply");
  if (!path) GTEST_SKIP() << "igea.ply not found";
  const TriMesh mesh = loadMesh(*path).mesh;
  // Parts: the faces with n.z >= 0 (along +z) and n.z < 0 (along -z), each
  // split into edge-connected components by a union-find over shared edges.
  std::vector<int> parent(mesh.numFaces());
  for (int f = 0; f < mesh.numFaces(); ++f) parent[f] = f;
  auto root = [&](int f) {
    while (parent[f] != f) f = parent[f] = parent[parent[f]];
    return f;
  };
  auto up = [&](int f) { return faceAreaVector(mesh, f).z() >= 0; };
  std::unordered_map<uint64_t, int> edgeFace;
  for (int f = 0; f < mesh.numFaces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = mesh.F[f][k], b = mesh.F[f][(k + 1) % 3];
      const auto [it, isNew] = edgeFace.emplace(std::min(a, b) << 32 | std::max(a, b), f);
      if (!isNew && up(it->second) == up(f)) parent[root(f)] = root(it->second);
    }
  std::unordered_map<int, int> partOf;
  std::vector<int> labels(mesh.numFaces());
  std::vector<Vec3> directions;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const auto [it, isNew] = partOf.emplace(root(f), static_cast<int>(directions.size()));
    if (isNew) directions.push_back(up(f) ? Vec3::UnitZ() : Vec3(-Vec3::UnitZ()));
    labels[f] = it->second;
  }
  std::string input;
  const std::string dir = writeOutput("igea", mesh, labels, directions, &input);
  const CheckReport report = timedCheck(input, dir, ("igea " + std::to_string(mesh.numFaces()) + " faces, " +
                                                     std::to_string(directions.size()) + " parts").c_str());
  for (const char* name : {"files", "labels"})
    for (const CheckItem& item : report.global)
      if (item.name == name) EXPECT_TRUE(item.ok) << item.detail;
  for (const PartCheck& part : report.parts) EXPECT_TRUE(part.items[0].ok) << part.id << ": " << part.items[0].detail;
}

}  // namespace
}  // namespace parting
