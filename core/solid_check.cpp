#include "core/solid_check.h"

#include "core/mesh_boolean.h"
#include "core/mesh_io.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <numeric>

namespace parting {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;

std::string at(const Vec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", p.x(), p.y(), p.z());
  return buf;
}

struct HalfEdge {
  uint64_t key;  // undirected (min, max)
  int from, to, face;
};

// Closed / edge-manifold / consistently oriented from sorted half-edges.
void checkEdges(const TriMesh& m, SolidReport& r) {
  std::vector<HalfEdge> half;
  for (int f = 0; f < m.numFaces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.F[f][k], b = m.F[f][(k + 1) % 3];
      const uint64_t lo = static_cast<uint32_t>(std::min(a, b)), hi = static_cast<uint32_t>(std::max(a, b));
      half.push_back({lo << 32 | hi, a, b, f});
    }
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) { return x.key < y.key; });
  r.closed = r.edgeManifold = r.consistentlyOriented = true;
  const auto fail = [&](bool& flag, const std::string& what, const HalfEdge& e) {
    if (flag && r.problem.empty()) r.problem = what + " at edge " + at(m.V[e.from]) + "-" + at(m.V[e.to]);
    flag = false;
  };
  for (size_t i = 0; i < half.size();) {
    size_t j = i + 1;
    while (j < half.size() && half[j].key == half[i].key) ++j;
    if (j - i == 1) fail(r.closed, "open: a boundary edge", half[i]);
    if (j - i > 2) fail(r.edgeManifold, "non-manifold: an edge with " + std::to_string(j - i) + " faces", half[i]);
    if (j - i == 2 && half[i].from == half[i + 1].from) fail(r.consistentlyOriented, "faces disagree in orientation", half[i]);
    i = j;
  }
}

// Each vertex's faces must form one fan: walk the faces around the vertex
// through shared edges and compare with the number of faces it has.
void checkVertices(const TriMesh& m, SolidReport& r) {
  const int nv = m.numVertices();
  std::vector<std::vector<int>> around(nv);
  for (int f = 0; f < m.numFaces(); ++f)
    for (int v : m.F[f]) around[v].push_back(f);
  r.vertexManifold = true;
  for (int v = 0; v < nv && r.vertexManifold; ++v) {
    const std::vector<int>& faces = around[v];
    if (faces.empty()) continue;
    // The other two corners of each face; union-find over faces sharing one.
    std::vector<int> parent(faces.size());
    std::iota(parent.begin(), parent.end(), 0);
    const auto root = [&](int i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    std::vector<std::pair<int, int>> corners;  // (other vertex, index in faces)
    for (size_t i = 0; i < faces.size(); ++i)
      for (int w : m.F[faces[i]])
        if (w != v) corners.push_back({w, static_cast<int>(i)});
    std::sort(corners.begin(), corners.end());
    for (size_t i = 1; i < corners.size(); ++i)
      if (corners[i].first == corners[i - 1].first) parent[root(corners[i].second)] = root(corners[i - 1].second);
    int fans = 0;
    for (size_t i = 0; i < faces.size(); ++i) fans += root(static_cast<int>(i)) == static_cast<int>(i);
    if (fans > 1) {
      r.vertexManifold = false;
      if (r.problem.empty()) r.problem = "non-manifold vertex (" + std::to_string(fans) + " fans) at " + at(m.V[v]);
    }
  }
}

void checkDegenerate(const TriMesh& m, SolidReport& r) {
  const int f = firstDegenerateFace(m);
  r.noDegenerateFaces = f < 0;
  if (f >= 0 && r.problem.empty())
    r.problem = "degenerate (zero-area) face " + std::to_string(f) + " at " + at(m.V[m.F[f][0]]);
}

void checkSelfIntersections(const TriMesh& m, SolidReport& r) {
  CgalMesh cm;
  std::vector<CgalMesh::Vertex_index> vi;
  vi.reserve(m.V.size());
  for (const Vec3& p : m.V) vi.push_back(cm.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z())));
  for (const Face& t : m.F)
    if (cm.add_face(vi[t[0]], vi[t[1]], vi[t[2]]) == CgalMesh::null_face()) {
      r.problem = "cannot build a surface mesh (non-manifold)";
      return;
    }
  r.noSelfIntersections = !CGAL::Polygon_mesh_processing::does_self_intersect(cm);
  if (!r.noSelfIntersections && r.problem.empty()) r.problem = "the surface intersects itself";
}

// Signed volume per edge-connected component (all must enclose space outward).
void checkOutward(const TriMesh& m, SolidReport& r) {
  std::vector<int> parent(m.V.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const Face& t : m.F) parent[root(t[1])] = root(t[0]), parent[root(t[2])] = root(t[0]);
  std::vector<double> volume(m.V.size(), 0.0);
  for (const Face& t : m.F) volume[root(t[0])] += m.V[t[0]].dot(m.V[t[1]].cross(m.V[t[2]])) / 6.0;
  r.volume = std::accumulate(volume.begin(), volume.end(), 0.0);
  r.outward = true;
  for (size_t v = 0; v < m.V.size(); ++v)
    if (root(static_cast<int>(v)) == static_cast<int>(v) && volume[v] < 0.0) {
      r.outward = false;
      if (r.problem.empty()) r.problem = "a component encloses negative volume (faces point inward), at " + at(m.V[v]);
    }
  if (!(r.volume > 0.0) && r.problem.empty()) r.problem = "volume is not positive";
}

}  // namespace

nlohmann::json SolidReport::toJson() const {
  return {{"ok", ok()},
          {"closed", closed},
          {"edge_manifold", edgeManifold},
          {"vertex_manifold", vertexManifold},
          {"consistently_oriented", consistentlyOriented},
          {"no_degenerate_faces", noDegenerateFaces},
          {"no_self_intersections", noSelfIntersections},
          {"outward", outward},
          {"volume", volume},
          {"problem", problem}};
}

SolidReport checkSolid(const TriMesh& mesh) {
  SolidReport r;
  if (mesh.F.empty()) {
    r.problem = "no faces";
    return r;
  }
  checkEdges(mesh, r);
  checkVertices(mesh, r);
  checkDegenerate(mesh, r);
  checkOutward(mesh, r);
  if (r.closed && r.edgeManifold && r.vertexManifold && r.consistentlyOriented) checkSelfIntersections(mesh, r);
  return r;
}

CheckItem checkSolidFile(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  if (!std::filesystem::exists(path)) return {"solid", false, path + ": missing", 1};
  try {
    const SolidReport r = checkSolid(readTriangles(path));
    char volume[32];
    std::snprintf(volume, sizeof volume, "%.6g", r.volume);
    if (r.ok()) return {"solid", true, std::string("closed, manifold, outward solid, volume ") + volume};
    return {"solid", false, name + ": " + r.problem, 1};
  } catch (const std::exception& e) {
    return {"solid", false, e.what(), 1};
  }
}

}  // namespace parting
