#include "tests/support.h"

#include <algorithm>

#include "core/check.h"
#include "core/default_model.h"
#include "core/parts.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>

namespace fs = std::filesystem;

namespace parting::test {

std::optional<std::string> sharedMesh(const std::string& name) {
  const fs::path p = fs::path(PARTING_SOURCE_DIR) / ".." / "shared" / "meshes" / name;
  if (fs::exists(p)) return fs::canonical(p).string();
  return std::nullopt;
}

std::optional<std::string> cgalDemoMesh(const std::string& name) {
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  const std::string archive = "/usr/share/doc/libcgal-dev/data.tar.gz";
  if (!fs::exists(archive)) return std::nullopt;
  const fs::path dir = fs::path(PARTING_BINARY_DIR) / "cgal-demo-data";
  const fs::path file = dir / "data" / "meshes" / name;
  if (fs::exists(file)) return file.string();
  fs::create_directories(dir);
  const std::string cmd = "tar -xzf " + archive + " -C '" + dir.string() + "' 'data/meshes/" + name + "' 2>/dev/null";
  if (std::system(cmd.c_str()) != 0 || !fs::exists(file)) return std::nullopt;
  return file.string();
}

std::vector<TriMesh> emittedParts(const DeformedResult& d) {
  std::vector<TriMesh> parts;
  for (int id = 0; id < static_cast<int>(d.parts.size()); ++id)
    parts.push_back(extractPartMesh(d.deformed, d.deformedFacePart, id));
  return parts;
}

void expectHeightFields(const DeformedResult& d, bool shell) {
  const std::vector<TriMesh> parts = emittedParts(d);
  std::vector<Vec3> directions;
  for (size_t p = 0; p < parts.size(); ++p) {
    const Vec3& dir = d.parts[p].direction;
    directions.push_back(dir);
    EXPECT_TRUE(checkC1(parts[p], dir).ok) << "part " << p << ": " << checkC1(parts[p], dir).detail;
    EXPECT_TRUE(checkC2(parts[p], dir).ok) << "part " << p << ": " << checkC2(parts[p], dir).detail;
    EXPECT_TRUE(checkConnected(parts[p]).ok) << "part " << p;
  }
  if (shell)
    for (const CheckItem& item : checkC3(parts, directions)) EXPECT_TRUE(item.ok) << item.detail;
  EXPECT_TRUE(d.failures.empty());
}

std::string scratchDir(const std::string& testName) {
  const fs::path dir = fs::path(PARTING_BINARY_DIR) / "test-scratch" / testName;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string partingExecutable() { return PARTING_EXECUTABLE; }

int runCommand(const std::string& command, std::string* output) {
  std::string full = command + " 2>&1";
  FILE* pipe = popen(full.c_str(), "r");
  if (!pipe) return -1;
  char buffer[4096];
  std::string text;
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) text.append(buffer, n);
  const int status = pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

namespace {

// Latitude/longitude grid between polar angles [theta0, theta1]; a pole vertex
// is added where theta reaches 0 or pi.
TriMesh makeSphereBand(int rings, int segments, double r, double theta1) {
  TriMesh m;
  m.V.push_back({0, 0, r});  // north pole
  for (int i = 1; i <= rings; ++i) {
    const double theta = theta1 * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * M_PI * j / segments;
      m.V.push_back({r * std::sin(theta) * std::cos(phi), r * std::sin(theta) * std::sin(phi), r * std::cos(theta)});
    }
  }
  auto ring = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) m.F.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      m.F.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.F.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  return m;
}

}  // namespace

TriMesh makeSphere(int rings, int segments, double r) {
  TriMesh m = makeSphereBand(rings - 1, segments, r, M_PI * (rings - 1) / rings);
  const int south = m.numVertices();
  m.V.push_back({0, 0, -r});
  const int last = 1 + (rings - 2) * segments;
  for (int j = 0; j < segments; ++j) m.F.push_back({last + j, south, last + (j + 1) % segments});
  return m;
}

TriMesh makeHemisphere(int rings, int segments, double r) { return makeSphereBand(rings, segments, r, M_PI / 2); }

TriMesh makeSpiralRamp(double turns, int steps, int across) {
  TriMesh m;
  const double r0 = 0.5, r1 = 1.0, pitch = 0.15;  // rise per radian
  for (int i = 0; i <= steps; ++i) {
    const double theta = 2.0 * M_PI * turns * i / steps;
    for (int k = 0; k <= across; ++k) {
      const double r = r0 + (r1 - r0) * k / across;
      m.V.push_back({r * std::cos(theta), r * std::sin(theta), pitch * theta});
    }
  }
  auto id = [&](int i, int k) { return i * (across + 1) + k; };
  // Orientation (r, theta): the normal's z component is r > 0, so every face faces +z.
  for (int i = 0; i < steps; ++i)
    for (int k = 0; k < across; ++k) {
      m.F.push_back({id(i, k), id(i, k + 1), id(i + 1, k + 1)});
      m.F.push_back({id(i, k), id(i + 1, k + 1), id(i + 1, k)});
    }
  return m;
}

TriMesh makeBox(double sx, double sy, double sz, int s) {
  TriMesh m;
  const Vec3 size(sx, sy, sz);
  // For each side: origin corner and two edge axes a, b with a x b = outward normal.
  struct Side {
    Vec3 origin, a, b;
  };
  const Side sides[6] = {
      {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}},  // z = 0, normal -z
      {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  // z = 1, normal +z
      {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}},  // y = 0, normal -y
      {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}},  // y = 1, normal +y
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}},  // x = 0, normal -x
      {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},  // x = 1, normal +x
  };
  // Vertices are welded by exact position so the box is closed.
  auto vertex = [&](const Vec3& unit) {
    const Vec3 p = unit.cwiseProduct(size);
    for (int i = 0; i < m.numVertices(); ++i)
      if (m.V[i] == p) return i;
    m.V.push_back(p);
    return m.numVertices() - 1;
  };
  for (const Side& side : sides)
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j) {
        auto at = [&](int di, int dj) {
          return vertex(side.origin + side.a * double(i + di) / s + side.b * double(j + dj) / s);
        };
        const int v00 = at(0, 0), v10 = at(1, 0), v11 = at(1, 1), v01 = at(0, 1);
        m.F.push_back({v00, v10, v11});
        m.F.push_back({v00, v11, v01});
      }
  return m;
}

TriMesh makeDefaultModelForTests() {
  DefaultModelOptions o;
  o.segmentsAround = 96;
  o.segmentsTube = 40;
  return makeDefaultModel(o);
}

void writeMeshFile(const std::string& path, const TriMesh& mesh) {
  std::ofstream out(path);
  out.precision(17);
  for (const Vec3& p : mesh.V) out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const Face& f : mesh.F) out << "f " << f[0] + 1 << ' ' << f[1] + 1 << ' ' << f[2] + 1 << '\n';
}

std::vector<int> patchLabeling(const TriMesh& m, const MeshTopology& topo, int count, std::vector<Vec3>* dirs) {
  const int nf = m.numFaces();
  std::vector<Vec3> c(nf);
  for (int f = 0; f < nf; ++f) c[f] = (m.V[m.F[f][0]] + m.V[m.F[f][1]] + m.V[m.F[f][2]]) / 3.0;
  std::vector<int> seeds{0};
  std::vector<double> dist(nf, 1e300);
  while (static_cast<int>(seeds.size()) < count) {
    int best = 0;
    for (int f = 0; f < nf; ++f) {
      dist[f] = std::min(dist[f], (c[f] - c[seeds.back()]).squaredNorm());
      if (dist[f] > dist[best]) best = f;
    }
    seeds.push_back(best);
  }
  std::vector<int> part(nf, -1), queue;
  for (int k = 0; k < count; ++k) part[seeds[k]] = k, queue.push_back(seeds[k]);
  for (size_t i = 0; i < queue.size(); ++i)
    for (const int g : topo.faceNeighbors[queue[i]])
      if (g >= 0 && part[g] < 0) part[g] = part[queue[i]], queue.push_back(g);
  for (int& p : part) p = std::max(p, 0);
  dirs->assign(count, Vec3::Zero());
  for (int f = 0; f < nf; ++f) (*dirs)[part[f]] += faceAreaVector(m, f);
  for (Vec3& d : *dirs) d.normalize();
  return part;
}

}  // namespace parting::test
