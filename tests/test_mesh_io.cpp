// Mesh reading, validation and writing: every format round-trips, polygons are
// fan-triangulated in input order, each kind of bad input fails with a message
// that names the problem, fixes are reported, and the real meshes load.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>

#include "core/errors.h"
#include "core/mesh_io.h"
#include "core/mesh_validate.h"
#include "tests/support.h"

using namespace parting;
namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------
// Test files written by hand, independently of the code under test.

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

template <class T>
void appendRaw(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

std::string offText(const TriMesh& m) {
  std::ostringstream out;
  out.precision(9);
  out << "OFF\n" << m.numVertices() << ' ' << m.numFaces() << " 0\n";
  for (const Vec3& p : m.V) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const Face& f : m.F) out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  return out.str();
}

std::string plyHeader(const TriMesh& m, const char* format) {
  return std::string("ply\nformat ") + format + " 1.0\nelement vertex " + std::to_string(m.numVertices()) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(m.numFaces()) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string plyAscii(const TriMesh& m) {
  std::ostringstream out;
  out.precision(9);
  out << plyHeader(m, "ascii");
  for (const Vec3& p : m.V) out << float(p.x()) << ' ' << float(p.y()) << ' ' << float(p.z()) << '\n';
  for (const Face& f : m.F) out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  return out.str();
}

std::string plyBinary(const TriMesh& m) {
  std::string out = plyHeader(m, "binary_little_endian");
  for (const Vec3& p : m.V)
    for (int k = 0; k < 3; ++k) appendRaw(out, static_cast<float>(p[k]));
  for (const Face& f : m.F) {
    appendRaw(out, static_cast<uint8_t>(3));
    for (const int v : f) appendRaw(out, static_cast<int32_t>(v));
  }
  return out;
}

std::string stlAscii(const TriMesh& m) {
  std::ostringstream out;
  out.precision(9);
  out << "solid test\n";
  for (const Face& f : m.F) {
    out << "  facet normal 0 0 0\n    outer loop\n";
    for (const int v : f) out << "      vertex " << m.V[v].x() << ' ' << m.V[v].y() << ' ' << m.V[v].z() << '\n';
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid test\n";
  return out.str();
}

std::string stlBinary(const TriMesh& m) {
  std::string out(80, ' ');
  appendRaw(out, static_cast<uint32_t>(m.numFaces()));
  for (const Face& f : m.F) {
    for (int k = 0; k < 3; ++k) appendRaw(out, 0.0f);
    for (const int v : f)
      for (int k = 0; k < 3; ++k) appendRaw(out, static_cast<float>(m.V[v][k]));
    appendRaw(out, static_cast<uint16_t>(0));
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t chunk = 0;
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    for (size_t k = 0; k < 3; ++k) chunk = chunk << 8 | (k < n ? static_cast<uint8_t>(bytes[i + k]) : 0);
    for (size_t k = 0; k < 4; ++k) out += k <= n ? table[(chunk >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

// A glTF document with one mesh whose vertices are split per triangle (as
// exporters do at attribute seams), indices of `indexType`, under a node with
// `node` properties, itself a child of a root node.
struct GltfData {
  nlohmann::json json;
  std::string bin;
};

GltfData gltfOf(const TriMesh& m, int indexType, const nlohmann::json& node) {
  GltfData g;
  for (const Face& f : m.F)
    for (const int v : f)
      for (int k = 0; k < 3; ++k) appendRaw(g.bin, static_cast<float>(m.V[v][k]));
  const size_t positionsBytes = g.bin.size();
  const int corners = 3 * m.numFaces();
  for (int i = 0; i < corners; ++i) {
    if (indexType == 5121) appendRaw(g.bin, static_cast<uint8_t>(i));
    if (indexType == 5123) appendRaw(g.bin, static_cast<uint16_t>(i));
    if (indexType == 5125) appendRaw(g.bin, static_cast<uint32_t>(i));
  }
  while (g.bin.size() % 4) g.bin += '\0';
  const auto box = boundingBox(m);
  nlohmann::json child = node;
  child["mesh"] = 0;
  g.json = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"children", {1}}}, child}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"mode", 4}}}}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", corners},
         {"type", "VEC3"},
         {"min", {box[0].x(), box[0].y(), box[0].z()}},
         {"max", {box[1].x(), box[1].y(), box[1].z()}}},
        {{"bufferView", 1}, {"componentType", indexType}, {"count", corners}, {"type", "SCALAR"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", positionsBytes}},
        {{"buffer", 0}, {"byteOffset", positionsBytes}, {"byteLength", g.bin.size() - positionsBytes}}}},
      {"buffers", {{{"byteLength", g.bin.size()}}}},
  };
  return g;
}

std::string gltfText(GltfData g) {
  g.json["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(g.bin);
  return g.json.dump();
}

std::string glbBytes(const GltfData& g) {
  std::string json = g.json.dump();
  while (json.size() % 4) json += ' ';
  std::string out = "glTF";
  appendRaw(out, uint32_t(2));
  appendRaw(out, static_cast<uint32_t>(12 + 8 + json.size() + 8 + g.bin.size()));
  appendRaw(out, static_cast<uint32_t>(json.size()));
  out += "JSON" + json;
  appendRaw(out, static_cast<uint32_t>(g.bin.size()));
  out += std::string("BIN\0", 4) + g.bin;
  return out;
}

// ---------------------------------------------------------------------------
// Generated meshes with known defects.

// Closed cone (apex, circle, centre of the base) pointing along `axis` from `apex`.
TriMesh makeCone(const Vec3& apex, double axis, int segments = 12) {
  TriMesh m;
  m.V.push_back(apex);
  for (int j = 0; j < segments; ++j) {
    const double phi = 2 * M_PI * j / segments;
    m.V.push_back(apex + Vec3(std::cos(phi), std::sin(phi), axis));
  }
  m.V.push_back(apex + Vec3(0, 0, axis));
  const int centre = segments + 1;
  for (int j = 0; j < segments; ++j) {
    const int a = 1 + j, b = 1 + (j + 1) % segments;
    if (axis > 0)
      m.F.push_back({0, b, a}), m.F.push_back({centre, a, b});
    else
      m.F.push_back({0, a, b}), m.F.push_back({centre, b, a});
  }
  return m;
}

TriMesh concatenated(const TriMesh& a, const TriMesh& b, bool shareFirstVertex) {
  TriMesh m = a;
  const int offset = a.numVertices() - (shareFirstVertex ? 1 : 0);
  for (int v = shareFirstVertex ? 1 : 0; v < b.numVertices(); ++v) m.V.push_back(b.V[v]);
  for (Face f : b.F) {
    for (int& v : f) v = shareFirstVertex && v == 0 ? 0 : v + offset;
    m.F.push_back(f);
  }
  return m;
}

// A Moebius strip: a band with one half twist, `n` quads along it.
TriMesh makeMoebius(int n = 24) {
  TriMesh m;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    for (const double s : {-0.3, 0.3}) {
      const double r = 1 + s * std::cos(t / 2);
      m.V.push_back({r * std::cos(t), r * std::sin(t), s * std::sin(t / 2)});
    }
  }
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1;
    // The last quad joins the first one after half a turn: the two rails swap.
    const int c = i + 1 < n ? 2 * (i + 1) : 1, d = i + 1 < n ? 2 * (i + 1) + 1 : 0;
    m.F.push_back({a, c, d});
    m.F.push_back({a, d, b});
  }
  return m;
}

double volumeOf(const LoadedMesh& loaded) { return signedVolume(loaded.mesh); }

bool anyWarningContains(const LoadedMesh& loaded, const std::string& words) {
  for (const std::string& w : loaded.warnings)
    if (w.find(words) != std::string::npos) return true;
  return false;
}

// Runs `load` and checks that it throws an InputError whose message contains every one of `words`.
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

// Every face of `loaded` has the corners of the same face of `expected`, up to `tolerance`,
// in the same cyclic order (orientation kept).
void expectSameTriangles(const TriMesh& expected, const TriMesh& loaded, double tolerance) {
  ASSERT_EQ(loaded.numFaces(), expected.numFaces());
  for (int f = 0; f < expected.numFaces(); ++f)
    for (int k = 0; k < 3; ++k)
      ASSERT_LE((loaded.V[loaded.F[f][k]] - expected.V[expected.F[f][k]]).norm(), tolerance) << "face " << f;
}

class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override { dir = test::scratchDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  std::string file(const std::string& name) const { return (fs::path(dir) / name).string(); }
  std::string dir;
};

}  // namespace

// ---------------------------------------------------------------------------
// Round trips

TEST_F(MeshIo, EveryFormatRoundTripsABoxAndASphere) {
  const TriMesh shapes[] = {test::makeBox(1, 2, 3, 2), test::makeSphere(8, 16)};
  for (const TriMesh& shape : shapes) {
    const std::vector<std::pair<std::string, std::string>> files = {
        {"a.off", offText(shape)},
        {"a_ascii.ply", plyAscii(shape)},
        {"a_binary.ply", plyBinary(shape)},
        {"a_ascii.stl", stlAscii(shape)},
        {"a_binary.stl", stlBinary(shape)},
        {"a.gltf", gltfText(gltfOf(shape, 5123, nlohmann::json::object()))},
        {"a.glb", glbBytes(gltfOf(shape, 5125, nlohmann::json::object()))}};
    test::writeMeshFile(file("a.obj"), shape);
    std::vector<std::string> paths = {file("a.obj")};
    for (const auto& [name, bytes] : files) writeBytes(file(name), bytes), paths.push_back(file(name));
    for (const std::string& path : paths) {
      SCOPED_TRACE(path);
      const LoadedMesh loaded = loadMesh(path);
      EXPECT_TRUE(loaded.warnings.empty()) << loaded.warnings.front();
      EXPECT_EQ(loaded.inputTriangles, shape.numFaces());
      EXPECT_EQ(loaded.mesh.numVertices(), shape.numVertices());  // STL and glTF are welded back together
      EXPECT_EQ(loaded.components, 1);
      EXPECT_EQ(loaded.boundaryEdges, 0);
      expectSameTriangles(shape, loaded.mesh, 1e-6);  // float formats
      for (int f = 0; f < shape.numFaces(); ++f) EXPECT_EQ(loaded.inputToFace[f], f);
      EXPECT_NEAR(volumeOf(loaded), signedVolume(shape), 1e-5);
    }
  }
}

TEST_F(MeshIo, WrittenObjAndStlReadBack) {
  TriMesh m = test::makeSphere(10, 20);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-1e-3, 1e-3);
  for (Vec3& p : m.V) p += Vec3(jitter(rng), jitter(rng), jitter(rng)) + Vec3(1.0 / 3.0, 0.1, 1e5);
  writeObj(file("s.obj"), m);
  const TriMesh obj = readTriangles(file("s.obj"));
  ASSERT_EQ(obj.V.size(), m.V.size());
  for (size_t v = 0; v < m.V.size(); ++v) EXPECT_EQ(obj.V[v], m.V[v]) << "%.17g must round-trip exactly";
  EXPECT_EQ(obj.F, m.F);
  EXPECT_FALSE(fs::exists(file("s.obj.tmp")));

  writeStl(file("s.stl"), m);
  EXPECT_EQ(fs::file_size(file("s.stl")), 84u + 50u * m.F.size());
  const LoadedMesh stl = loadMesh(file("s.stl"));
  expectSameTriangles(m, stl.mesh, 1e5 * 1e-7);
  // The stored normal is the unit face normal.
  std::ifstream in(file("s.stl"), std::ios::binary);
  in.seekg(84);
  float n[3];
  in.read(reinterpret_cast<char*>(n), sizeof n);
  const Vec3 expected = faceNormal(m, 0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(n[k], expected[k], 1e-6);
}

TEST_F(MeshIo, GltfNodeTransformsAreApplied) {
  const TriMesh box = test::makeBox(1, 2, 3);
  // Translation + scale on the child node: positions move, the winding stays.
  const nlohmann::json trs = {{"translation", {1, 2, 3}}, {"scale", {2, 2, 2}}};
  writeBytes(file("trs.gltf"), gltfText(gltfOf(box, 5121, trs)));
  const LoadedMesh moved = loadMesh(file("trs.gltf"));
  TriMesh expected = box;
  for (Vec3& p : expected.V) p = 2 * p + Vec3(1, 2, 3);
  expectSameTriangles(expected, moved.mesh, 1e-6);
  EXPECT_TRUE(moved.warnings.empty());
  // A mirroring matrix reverses the winding; the reader undoes that, so no orientation fix is needed.
  const nlohmann::json mirror = {{"matrix", {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1}}};
  writeBytes(file("mirror.glb"), glbBytes(gltfOf(box, 5123, mirror)));
  const LoadedMesh mirrored = loadMesh(file("mirror.glb"));
  EXPECT_TRUE(mirrored.warnings.empty()) << mirrored.warnings.front();
  EXPECT_NEAR(volumeOf(mirrored), 6.0, 1e-9);
  const auto bounds = boundingBox(mirrored.mesh);
  EXPECT_NEAR(bounds[0].x(), 4.0, 1e-9);
  EXPECT_NEAR(bounds[1].x(), 5.0, 1e-9);
}

TEST_F(MeshIo, GltfWithoutSceneReadsAllMeshes) {
  const TriMesh box = test::makeBox(1, 1, 1);
  GltfData g = gltfOf(box, 5123, nlohmann::json::object());
  g.json.erase("scene");
  g.json.erase("scenes");
  g.json.erase("nodes");
  writeBytes(file("noscene.gltf"), gltfText(g));
  const LoadedMesh loaded = loadMesh(file("noscene.gltf"));
  expectSameTriangles(box, loaded.mesh, 0.0);
  EXPECT_TRUE(anyWarningContains(loaded, "no scene"));
  // A primitive that is not made of triangles is skipped with a warning.
  g = gltfOf(box, 5123, nlohmann::json::object());
  g.json["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"mode", 1}});
  writeBytes(file("lines.glb"), glbBytes(g));
  const LoadedMesh lines = loadMesh(file("lines.glb"));
  EXPECT_EQ(lines.mesh.numFaces(), 12);
  EXPECT_TRUE(anyWarningContains(lines, "ignored 1 glTF primitive"));
  // Indices past the vertex count are an error naming the index.
  g = gltfOf(box, 5123, nlohmann::json::object());
  g.json["accessors"][0]["count"] = 20;
  writeBytes(file("range.glb"), glbBytes(g));
  expectInputError([&] { loadMesh(file("range.glb")); }, {"range.glb", "index 20 out of range"});
  g = gltfOf(box, 5123, nlohmann::json::object());
  g.json["meshes"][0]["primitives"][0]["indices"] = 7;
  writeBytes(file("accessor.glb"), glbBytes(g));
  expectInputError([&] { loadMesh(file("accessor.glb")); }, {"accessor.glb"});
}

TEST_F(MeshIo, PolygonsAreFanTriangulatedInInputOrder) {
  writeBytes(file("poly.obj"),
             "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nv 3 0 0\nv 4 1 0\nv 3 1 0\n"
             "f 1 2 3 4 5\nf 6/1/1 7//2 8/3\n");
  const LoadedMesh obj = loadMesh(file("poly.obj"));
  ASSERT_EQ(obj.inputTriangles, 4);
  const std::vector<Face> expected = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {5, 6, 7}};
  EXPECT_EQ(obj.mesh.F, expected);
  writeBytes(file("poly.off"), "OFF\n6 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n2 1 0\n4 0 1 2 3\n4 1 4 5 2\n");
  const LoadedMesh off = loadMesh(file("poly.off"));
  EXPECT_EQ(off.mesh.F, (std::vector<Face>{{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}}));
  EXPECT_EQ(off.boundaryEdges, 6);
}

TEST_F(MeshIo, OffVariantsAreRead) {
  // Counts on the header line, comments, colours after coordinates and indices.
  writeBytes(file("c.off"),
             "COFF 3 1 0\n# a comment\n0 0 0 255 0 0 255\n\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2 9 9 9\n");
  const LoadedMesh c = loadMesh(file("c.off"));
  EXPECT_EQ(c.mesh.F, (std::vector<Face>{{0, 1, 2}}));
  EXPECT_EQ(c.mesh.V[1], Vec3(1, 0, 0));
  // Binary OFF goes through OpenMesh (little-endian counts, float32 coordinates, uint32 indices).
  const TriMesh box = test::makeBox(1, 2, 3);
  std::string binary = "OFF BINARY\n";
  for (const int n : {box.numVertices(), box.numFaces(), 0}) appendRaw(binary, static_cast<uint32_t>(n));
  for (const Vec3& p : box.V)
    for (int k = 0; k < 3; ++k) appendRaw(binary, static_cast<float>(p[k]));
  for (const Face& f : box.F) {
    appendRaw(binary, uint32_t(3));
    for (const int v : f) appendRaw(binary, static_cast<uint32_t>(v));
  }
  writeBytes(file("b.off"), binary);
  expectSameTriangles(box, loadMesh(file("b.off")).mesh, 0.0);
  writeBytes(file("bhuge.off"), "OFF BINARY\n" + std::string("\xff\xff\xff\x7f\x01\0\0\0\0\0\0\0", 12));
  expectInputError([&] { loadMesh(file("bhuge.off")); }, {"more than the file can hold"});
  writeBytes(file("4d.off"), "4OFF\n1 0 0\n0 0 0 1\n");
  expectInputError([&] { loadMesh(file("4d.off")); }, {"3D"});
  writeBytes(file("short.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n");
  expectInputError([&] { loadMesh(file("short.off")); }, {"file ends after 2 of 3 vertices"});
  writeBytes(file("header.off"), "ply\n");
  expectInputError([&] { loadMesh(file("header.off")); }, {"no OFF header"});
}

TEST_F(MeshIo, ObjNegativeIndicesAreRelative) {
  writeBytes(file("rel.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n");
  EXPECT_EQ(loadMesh(file("rel.obj")).mesh.F, (std::vector<Face>{{0, 1, 2}}));
}

// ---------------------------------------------------------------------------
// Bad input

TEST_F(MeshIo, MissingUnknownAndDirectoryPathsAreRejected) {
  expectInputError([&] { loadMesh(file("nothere.obj")); }, {"nothere.obj", "not found"});
  writeBytes(file("mesh.xyz"), "1 2 3\n");
  expectInputError([&] { loadMesh(file("mesh.xyz")); }, {"unknown extension", ".xyz"});
  fs::create_directories(file("folder.obj"));
  expectInputError([&] { loadMesh(file("folder.obj")); }, {"directory"});
}

TEST_F(MeshIo, GarbageAndEmptyFilesAreRejected) {
  std::string garbage;
  std::mt19937 rng(3);
  for (int i = 0; i < 2000; ++i) garbage += static_cast<char>(rng() & 0xff);
  garbage[10] = '\0';
  for (const std::string ext : {"obj", "off", "ply", "stl", "gltf", "glb"}) {
    SCOPED_TRACE(ext);
    writeBytes(file("garbage." + ext), garbage);
    expectInputError([&] { loadMesh(file("garbage." + ext)); }, {"garbage." + ext});
    writeBytes(file("empty." + ext), "");
    expectInputError([&] { loadMesh(file("empty." + ext)); }, {"empty." + ext});
  }
  expectInputError([&] { loadMesh(file("garbage.obj")); }, {"binary data"});
  expectInputError([&] { loadMesh(file("garbage.ply")); }, {"cannot parse"});
  expectInputError([&] { loadMesh(file("empty.obj")); }, {"no faces"});
  expectInputError([&] { loadMesh(file("empty.stl")); }, {"no faces"});
  writeBytes(file("bad.obj"), "v 0 0 0\nv 1 x 0\n");
  expectInputError([&] { loadMesh(file("bad.obj")); }, {"line 2", "vertex"});
  writeBytes(file("badface.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 z\n");
  expectInputError([&] { loadMesh(file("badface.obj")); }, {"line 4", "'z'"});
  writeBytes(file("huge.off"), "OFF\n2000000000 2000000000 0\n0 0 0\n");
  expectInputError([&] { loadMesh(file("huge.off")); }, {"huge.off", "more than the file can hold"});
}

TEST_F(MeshIo, PlyWithAnUnreadableValueSaysSo) {
  // OpenMesh's ASCII reader would go on past "nan" with a failed stream.
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  writeBytes(file("nan.ply"), header + "0 0 0\nnan 1 0\n0 1 0\n3 0 1 2\n");
  expectInputError([&] { loadMesh(file("nan.ply")); }, {"nan.ply", "line 11", "'nan' is not a finite number"});
  writeBytes(file("word.ply"), header + "0 0 0\n1 0 0\n0 1 0\n3 0 x 2\n");
  expectInputError([&] { loadMesh(file("word.ply")); }, {"word.ply", "line 13", "'x'"});
  writeBytes(file("fine.ply"), header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(loadMesh(file("fine.ply")).mesh.F.size(), 1u);
}

TEST_F(MeshIo, NanCoordinatesAreRejected) {
  writeBytes(file("nan.obj"), "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n");
  expectInputError([&] { loadMesh(file("nan.obj")); }, {"1 vertex", "NaN", "vertex 2"});
  TriMesh box = test::makeBox(1, 1, 1);
  box.V[3].z() = std::numeric_limits<double>::infinity();
  writeBytes(file("inf.stl"), stlBinary(box));
  expectInputError([&] { loadMesh(file("inf.stl")); }, {"infinite"});
}

TEST_F(MeshIo, OutOfRangeIndicesAreRejected) {
  writeBytes(file("range.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\nf 0 1 2\n");
  expectInputError([&] { loadMesh(file("range.obj")); }, {"2 faces", "out-of-range", "input face 1", "vertex 8"});
  expectInputError([&] { readTriangles(file("range.obj")); }, {"input face 1"});
  writeBytes(file("range.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  expectInputError([&] { loadMesh(file("range.off")); }, {"out-of-range", "vertex 7"});
}

TEST_F(MeshIo, NonManifoldEdgeIsRejected) {
  TriMesh box = test::makeBox(1, 1, 1);
  // A fin on the box edge between (0,0,0) and (1,0,0): that edge now has three faces.
  const int a = 0, b = box.F[0][2];
  ASSERT_NE(b, a);
  box.V.push_back({0.5, -1, -1});
  box.F.push_back({a, b, box.numVertices() - 1});
  test::writeMeshFile(file("fin.obj"), box);
  expectInputError([&] { loadMesh(file("fin.obj")); }, {"1 non-manifold edge", "between vertices", "at ("});
}

TEST_F(MeshIo, ConesTouchingAtTheTipAreANonManifoldVertex) {
  const TriMesh up = makeCone({0, 0, 0}, 1.0), down = makeCone({0, 0, 0}, -1.0);
  // Each cone alone is a valid closed mesh.
  test::writeMeshFile(file("cone.obj"), up);
  EXPECT_GT(volumeOf(loadMesh(file("cone.obj"))), 0.0);
  test::writeMeshFile(file("cones.obj"), concatenated(up, down, true));
  expectInputError([&] { loadMesh(file("cones.obj")); }, {"1 non-manifold vertex", "vertex 0", "(0, 0, 0)", "2 fans"});
}

TEST_F(MeshIo, MoebiusStripIsNonOrientable) {
  test::writeMeshFile(file("moebius.obj"), makeMoebius());
  expectInputError([&] { loadMesh(file("moebius.obj")); }, {"non-orientable", "edge between vertices"});
}

TEST_F(MeshIo, OneFlippedFaceIsReorientedWithAWarning) {
  TriMesh box = test::makeBox(1, 2, 3, 2);
  std::swap(box.F[5][1], box.F[5][2]);
  test::writeMeshFile(file("flipped.obj"), box);
  const LoadedMesh loaded = loadMesh(file("flipped.obj"));
  ASSERT_EQ(loaded.warnings.size(), 1u);
  EXPECT_TRUE(anyWarningContains(loaded, "reoriented 1 face")) << loaded.warnings[0];
  for (int f = 0; f < box.numFaces(); ++f) EXPECT_EQ(loaded.flipped[f], f == 5 ? 1 : 0);
  EXPECT_NEAR(volumeOf(loaded), 6.0, 1e-12);
  expectSameTriangles(test::makeBox(1, 2, 3, 2), loaded.mesh, 0.0);
  // Without fixOrientation the file's orientation is kept, but reported.
  LoadOptions keep;
  keep.fixOrientation = false;
  const LoadedMesh kept = loadMesh(file("flipped.obj"), keep);
  EXPECT_EQ(kept.mesh.F, box.F);
  EXPECT_TRUE(anyWarningContains(kept, "left as is"));
}

TEST_F(MeshIo, InwardMeshIsFlippedWholeWithAWarning) {
  TriMesh box = test::makeBox(1, 2, 3);
  for (Face& f : box.F) std::swap(f[1], f[2]);
  test::writeMeshFile(file("inward.obj"), box);
  const LoadedMesh loaded = loadMesh(file("inward.obj"));
  ASSERT_EQ(loaded.warnings.size(), 1u);
  EXPECT_TRUE(anyWarningContains(loaded, "inward")) << loaded.warnings[0];
  EXPECT_TRUE(anyWarningContains(loaded, "12 faces"));
  EXPECT_NEAR(volumeOf(loaded), 6.0, 1e-12);
  for (const char f : loaded.flipped) EXPECT_EQ(f, 1);
}

TEST_F(MeshIo, InwardComponentAmongSeveralIsFlippedAlone) {
  TriMesh inner = test::makeSphere(6, 12, 0.5);
  for (Face& f : inner.F) std::swap(f[1], f[2]);
  const TriMesh m = concatenated(test::makeSphere(6, 12, 2.0), inner, false);
  test::writeMeshFile(file("two.obj"), m);
  const LoadedMesh loaded = loadMesh(file("two.obj"));
  EXPECT_EQ(loaded.components, 2);
  EXPECT_TRUE(anyWarningContains(loaded, "closed component 1"));
  EXPECT_TRUE(anyWarningContains(loaded, "2 edge-connected components"));
  const int outerFaces = test::makeSphere(6, 12, 2.0).numFaces();
  for (int f = 0; f < loaded.mesh.numFaces(); ++f) EXPECT_EQ(loaded.flipped[f], f >= outerFaces ? 1 : 0);
}

TEST_F(MeshIo, OpenMeshKeepsItsOrientationAndCountsBoundary) {
  TriMesh h = test::makeHemisphere(4, 16);
  for (Face& f : h.F) std::swap(f[1], f[2]);  // inward-facing, but an open surface has no inside
  test::writeMeshFile(file("cap.obj"), h);
  const LoadedMesh loaded = loadMesh(file("cap.obj"));
  EXPECT_TRUE(loaded.warnings.empty());
  EXPECT_EQ(loaded.boundaryEdges, 16);
  EXPECT_EQ(loaded.mesh.F, h.F);
}

TEST_F(MeshIo, DegenerateFacesAreDroppedWithAWarning) {
  TriMesh box = test::makeBox(1, 1, 1);
  box.F.insert(box.F.begin() + 3, Face{1, 1, 2});  // repeated index
  box.V.push_back({0.5, 0.5, 2});
  box.V.push_back({0.5, 0.5, 3});
  box.V.push_back({0.5, 0.5, 4});
  const int n = box.numVertices();
  box.F.insert(box.F.begin() + 7, Face{n - 3, n - 2, n - 1});  // collinear: exactly zero area
  test::writeMeshFile(file("degenerate.obj"), box);
  const LoadedMesh loaded = loadMesh(file("degenerate.obj"));
  EXPECT_EQ(loaded.inputTriangles, 14);
  EXPECT_EQ(loaded.mesh.numFaces(), 12);
  EXPECT_EQ(loaded.mesh.numVertices(), 8);
  EXPECT_EQ(loaded.inputToFace[3], -1);
  EXPECT_EQ(loaded.inputToFace[7], -1);
  EXPECT_EQ(loaded.inputToFace[4], 3);
  EXPECT_EQ(loaded.inputToFace[13], 11);
  EXPECT_TRUE(anyWarningContains(loaded, "dropped 1 face with repeated vertex indices, first input face 3"));
  EXPECT_TRUE(anyWarningContains(loaded, "dropped 1 face with zero area, first input face 7"));
  EXPECT_TRUE(anyWarningContains(loaded, "removed 3 unused vertices"));
  EXPECT_NEAR(volumeOf(loaded), 1.0, 1e-12);
  LoadOptions strict;
  strict.dropDegenerate = false;
  expectInputError([&] { loadMesh(file("degenerate.obj"), strict); }, {"input face 3", "repeats"});
}

TEST_F(MeshIo, DegenerateStlTrianglesKeepInputFaceIds) {
  // OpenMesh's STL reader skips triangles whose corners coincide; the loader puts them back.
  TriMesh box = test::makeBox(1, 1, 1);
  box.F.insert(box.F.begin() + 4, Face{2, 2, 5});
  for (const bool binary : {true, false}) {
    const std::string path = file(binary ? "degenerate_b.stl" : "degenerate_a.stl");
    writeBytes(path, binary ? stlBinary(box) : stlAscii(box));
    const LoadedMesh loaded = loadMesh(path);
    EXPECT_EQ(loaded.inputTriangles, 13);
    EXPECT_EQ(loaded.inputToFace[4], -1);
    EXPECT_EQ(loaded.inputToFace[5], 4);
    EXPECT_TRUE(anyWarningContains(loaded, "first input face 4"));
    EXPECT_FALSE(anyWarningContains(loaded, "unused"));
    EXPECT_EQ(readTriangles(path).numFaces(), 13);
  }
}

TEST_F(MeshIo, ValidateMeshWorksOnASoupDirectly) {
  const LoadedMesh m = validateMesh(test::makeSphere(6, 12), "generated");
  EXPECT_EQ(m.path, "generated");
  EXPECT_EQ(m.components, 1);
  TriMesh empty;
  expectInputError([&] { validateMesh(empty, "generated"); }, {"generated: no faces"});
}

// ---------------------------------------------------------------------------
// Writers

TEST_F(MeshIo, WritersReportUnwritablePathsAndLeaveNoTemporaryFile) {
  const TriMesh box = test::makeBox(1, 1, 1);
  const std::string missing = file("no/such/dir/out.obj");
  expectInputError([&] { writeObj(missing, box); }, {missing, "cannot write"});
  expectInputError([&] { writeStl(file("no/out.stl"), box); }, {"out.stl"});
  expectInputError([&] { writeTextFile(file("no/out.txt"), "x"); }, {"out.txt"});
  // Renaming onto a directory fails after the temporary was written: it is removed again.
  fs::create_directories(file("taken.txt"));
  expectInputError([&] { writeTextFile(file("taken.txt"), "x"); }, {"taken.txt"});
  EXPECT_FALSE(fs::exists(file("taken.txt.tmp")));
  writeTextFile(file("t.txt"), "first");
  writeTextFile(file("t.txt"), "second\n");
  std::ifstream in(file("t.txt"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "second\n");
}

TEST_F(MeshIo, ReadTrianglesKeepsTheRawSoup) {
  writeBytes(file("raw.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nf 1 1 2\nf 1 2 3\n");
  const TriMesh raw = readTriangles(file("raw.obj"));
  EXPECT_EQ(raw.numVertices(), 4);
  EXPECT_EQ(raw.F, (std::vector<Face>{{0, 0, 1}, {0, 1, 2}}));
}

// ---------------------------------------------------------------------------
// Real meshes

TEST(MeshIoReal, SharedMeshesLoadWithTheirFaceCounts) {
  const std::vector<std::pair<std::string, int>> meshes = {
      {"spot.ply", 5856},       {"bimba.ply", 10000},    {"fertility.ply", 20000}, {"rocker-arm.ply", 20088},
      {"nefertiti.ply", 70000}, {"vaselion.ply", 77452}, {"horse.ply", 96966},     {"scorpion.ply", 99990},
      {"skull.ply", 100002},    {"igea.ply", 268686}};
  int found = 0;
  for (const auto& [name, faces] : meshes) {
    const auto path = test::sharedMesh(name);
    if (!path) continue;
    ++found;
    SCOPED_TRACE(name);
    const auto start = std::chrono::steady_clock::now();
    const LoadedMesh loaded = loadMesh(*path);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("  %-15s %7d faces %7d vertices  %.3f s\n", name.c_str(), loaded.mesh.numFaces(),
                loaded.mesh.numVertices(), seconds);
    EXPECT_EQ(loaded.inputTriangles, faces);
    EXPECT_EQ(loaded.mesh.numFaces(), faces);
    EXPECT_EQ(loaded.boundaryEdges, 0);
    EXPECT_GT(volumeOf(loaded), 0.0);
    EXPECT_EQ(anyWarningContains(loaded, "inward"), name == "horse.ply");
    EXPECT_FALSE(anyWarningContains(loaded, "reoriented"));
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
    if (name == "igea.ply") EXPECT_LT(seconds, 2.0);  // ~0.1 s CPU in Release; generous for a loaded machine
#endif
  }
  if (found == 0) GTEST_SKIP() << "../shared/meshes not present";
}

TEST(MeshIoReal, CgalDemoMeshesLoadOrFailCleanly) {
  int found = 0;
  for (const std::string name :
       {"lion.off", "dino.off", "bull.off", "pig.stl", "mannequin-devil.off", "ChineseDragon-10kv.off"}) {
    const auto path = test::cgalDemoMesh(name);
    if (!path) continue;
    ++found;
    try {
      const LoadedMesh loaded = loadMesh(*path);
      std::printf("  %-24s loaded: %d faces, %d components, %d boundary edges, %zu warnings\n", name.c_str(),
                  loaded.mesh.numFaces(), loaded.components, loaded.boundaryEdges, loaded.warnings.size());
      for (const std::string& w : loaded.warnings) std::printf("      warning: %s\n", w.c_str());
      EXPECT_GT(loaded.mesh.numFaces(), 0);
    } catch (const InputError& e) {
      std::printf("  %-24s rejected: %s\n", name.c_str(), e.what());
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos);
    }
  }
  if (found == 0) GTEST_SKIP() << "libcgal-demo data not installed";
}
