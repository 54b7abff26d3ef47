#include "core/height_field_solid.h"

#include "core/polygon_triangulation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace parting {

std::vector<std::array<int, 2>> boundaryEdges(const TriMesh& mesh) {
  // Half-edges sorted by their undirected key; a key seen once is boundary.
  std::vector<std::pair<uint64_t, std::array<int, 2>>> half;
  half.reserve(mesh.F.size() * 3);
  for (const Face& t : mesh.F)
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = static_cast<uint32_t>(t[k]), b = static_cast<uint32_t>(t[(k + 1) % 3]);
      half.push_back({std::min(a, b) << 32 | std::max(a, b), {t[k], t[(k + 1) % 3]}});
    }
  std::sort(half.begin(), half.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::array<int, 2>> out;
  for (size_t i = 0; i < half.size();) {
    size_t j = i + 1;
    while (j < half.size() && half[j].first == half[i].first) ++j;
    if (j - i == 1) out.push_back(half[i].second);
    i = j;
  }
  return out;
}

std::vector<std::vector<int>> boundaryLoops(const TriMesh& part) {
  std::unordered_map<int, int> next;
  for (const auto& [a, b] : boundaryEdges(part))
    if (!next.emplace(a, b).second) return {};
  std::vector<std::vector<int>> loops;
  std::unordered_map<int, char> used;
  for (const auto& [start, ignored] : next) {
    if (used.count(start)) continue;
    std::vector<int> loop;
    for (int v = start; !used.count(v);) {
      used[v] = 1;
      loop.push_back(v);
      const auto it = next.find(v);
      if (it == next.end()) return {};
      v = it->second;
      if (v != start && used.count(v)) return {};  // ran into another loop: not a simple chain
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

namespace {

double projectedArea(const TriMesh& m, const std::vector<Face>& faces) {
  double a = 0.0;
  for (const Face& t : faces) {
    const Vec3 &p = m.V[t[0]], &q = m.V[t[1]], &r = m.V[t[2]];
    a += 0.5 * ((q.x() - p.x()) * (r.y() - p.y()) - (q.y() - p.y()) * (r.x() - p.x()));
  }
  return a;
}

}  // namespace

std::vector<Face> footprintTriangulation(const TriMesh& part) {
  // A height field's projection is the footprint covered once, so the
  // triangulation of the boundary loops must have the same signed area as
  // the part's faces projected; anything else means the loops were misread.
  const double expected = projectedArea(part, part.F);
  const std::vector<std::vector<int>> loops = boundaryLoops(part);
  if (!loops.empty() && expected > 0.0) {
    std::vector<Vec2> points(part.V.size());
    for (size_t v = 0; v < part.V.size(); ++v) points[v] = part.V[v].head<2>();
    size_t distinct = 0;
    for (const auto& l : loops) distinct += l.size();
    try {
      std::vector<Face> faces = triangulateCycles(loops, points, distinct);
      if (!faces.empty() && std::abs(projectedArea(part, faces) - expected) <= 1e-9 * expected) return faces;
    } catch (const std::exception&) {
      // intersecting loops: fall through to the part's own triangulation
    }
  }
  return part.F;
}

namespace {

// The part, walls from its boundary to the plane z = planeZ, and the plane.
// `below`: the plane is under the part (stock: solid below the surface);
// otherwise over it (mold: solid above, the part's faces reversed).
TriMesh extrudeToPlane(const TriMesh& part, double planeZ, bool below) {
  TriMesh solid;
  solid.V = part.V;
  solid.F.reserve(2 * part.F.size());
  for (const Face& t : part.F) solid.F.push_back(below ? t : Face{t[0], t[2], t[1]});
  // The plane's copies of the vertices it uses (the boundary's, or all of them
  // when the footprint falls back to the part's own faces).
  std::vector<int> copy(part.V.size(), -1);
  const auto lifted = [&](int v) {
    if (copy[v] < 0) copy[v] = solid.numVertices(), solid.V.emplace_back(part.V[v].x(), part.V[v].y(), planeZ);
    return copy[v];
  };
  // Walls: a boundary edge a->b runs counter-clockwise around the footprint
  // seen from +z (outer loops) or clockwise (holes); the quad between it and
  // its copy in the plane then faces away from the footprint in both cases.
  for (const auto& [a, b] : boundaryEdges(part)) {
    const int a2 = lifted(a), b2 = lifted(b);
    if (below) {
      solid.F.push_back({b, a, a2});
      solid.F.push_back({b, a2, b2});
    } else {
      solid.F.push_back({a, b, b2});
      solid.F.push_back({a, b2, a2});
    }
  }
  // The plane: the footprint facing -z (below) or +z (above).
  for (const Face& t : footprintTriangulation(part)) {
    const Face c{lifted(t[0]), lifted(t[1]), lifted(t[2])};
    solid.F.push_back(below ? Face{c[0], c[2], c[1]} : c);
  }
  return solid;
}

}  // namespace

TriMesh millStock(const TriMesh& part, double baseZ) { return extrudeToPlane(part, baseZ, /*below=*/true); }

TriMesh moldBlock(const TriMesh& part, double backZ) { return extrudeToPlane(part, backZ, /*below=*/false); }

}  // namespace parting
