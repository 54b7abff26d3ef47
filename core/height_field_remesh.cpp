#include "core/height_field_remesh.h"

#include "core/errors.h"
#include "core/overlap.h"
#include "core/polygon_triangulation.h"
#include "core/projection.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <tuple>

namespace parting {

namespace {

// Read-only adjacency shared by all parts: vertex -> faces, and vertex ->
// (neighbour, edge) sorted by neighbour for edge look-ups.
struct Adjacency {
  std::vector<int> faceStart, faces;
  std::vector<int> edgeStart;
  std::vector<std::pair<int, int>> edges;

  Adjacency(const TriMesh& mesh, const MeshTopology& topo) {
    const int nv = mesh.numVertices();
    faceStart.assign(nv + 1, 0);
    for (const Face& t : mesh.F)
      for (const int v : t) ++faceStart[v + 1];
    for (int v = 0; v < nv; ++v) faceStart[v + 1] += faceStart[v];
    faces.resize(faceStart[nv]);
    std::vector<int> fill(faceStart.begin(), faceStart.end() - 1);
    for (int f = 0; f < mesh.numFaces(); ++f)
      for (const int v : mesh.F[f]) faces[fill[v]++] = f;
    edgeStart.assign(nv + 1, 0);
    for (const auto& e : topo.edgeVertices) ++edgeStart[e[0] + 1], ++edgeStart[e[1] + 1];
    for (int v = 0; v < nv; ++v) edgeStart[v + 1] += edgeStart[v];
    edges.resize(edgeStart[nv]);
    fill.assign(edgeStart.begin(), edgeStart.end() - 1);
    for (int e = 0; e < topo.numEdges(); ++e) {
      const auto& ev = topo.edgeVertices[e];
      edges[fill[ev[0]]++] = {ev[1], e};
      edges[fill[ev[1]]++] = {ev[0], e};
    }
    for (int v = 0; v < nv; ++v) std::sort(edges.begin() + edgeStart[v], edges.begin() + edgeStart[v + 1]);
  }

  int findEdge(int a, int b) const {
    const auto first = edges.begin() + edgeStart[a], last = edges.begin() + edgeStart[a + 1];
    const auto it = std::lower_bound(first, last, std::make_pair(b, -1));
    return it != last && it->first == b ? it->second : -1;
  }
};

struct Region {
  std::vector<int> faces;         // sorted input faces
  std::vector<Face> newFaces;     // the triangulation of its boundary polygons, CCW seen from +d
  std::vector<std::array<int, 2>> diagonals;  // new edges inside the polygon, (min, max)
  bool ok = false;
  std::string reason;             // why it is not ok (yet)
};

// Everything about one part. The shared per-face arrays (`deleted`) are only
// written at this part's faces, so parts can run concurrently.
class PartRemesher {
 public:
  PartRemesher(const TriMesh& mesh, const MeshTopology& topo, const Adjacency& adj, const std::vector<int>& facePart,
               int part, const Vec3& d, const RemeshOptions& options, std::vector<char>& deleted)
      : mesh_(mesh), topo_(topo), adj_(adj), facePart_(facePart), part_(part), frame_(makeFrame(d)),
        options_(options), deleted_(deleted) {}

  /// Deletes the violating faces and grows/triangulates their regions.
  /// Returns false when the part has nothing to remesh.
  bool run(const std::vector<int>& partFaces, const Progress& progress);
  /// Marks a region as failed (restoring its faces) and re-settles the others.
  void fail(size_t region, const std::string& reason);
  const std::vector<Region>& regions() const { return regions_; }
  /// Failure lines for the regions that are not ok.
  std::vector<std::string> failureLines() const;
  int part() const { return part_; }

 private:
  bool remeshable(int f) const;
  void projectPart();
  bool inRegion(int g) const { return g >= 0 && facePart_[g] == part_ && deleted_[g]; }
  std::vector<Region> findRegions();
  void triangulate(Region& r) const;
  std::vector<int> keptInteriorVertices(const Region& r, const std::vector<int>& boundaryVerts) const;
  std::pair<int, int> nextBoundaryEdge(int f, int k) const;
  bool edgeIsKept(const Region& r, int a, int b) const;
  bool flipDiagonal(Region& r, int a, int b) const;
  bool boundaryCycles(const Region& r, std::vector<std::vector<int>>& cycles, std::string& reason) const;
  bool polygonsAreUsable(const std::vector<std::vector<int>>& cycles, std::string& reason) const;
  void checkOverlaps(std::vector<Region>& regions) const;
  bool grow(Region& r);
  void restore(Region& r, const std::string& reason);
  void settle();

  const TriMesh& mesh_;
  const MeshTopology& topo_;
  const Adjacency& adj_;
  const std::vector<int>& facePart_;
  int part_;
  ProjectionFrame frame_;
  const RemeshOptions& options_;
  std::vector<char>& deleted_;
  std::vector<int> partFaces_;
  std::vector<Vec2> points_;    // projection of every mesh vertex (only this part's are set); empty between calls
  std::vector<int> violating_;  // the faces that had to go, sorted
  std::vector<Region> regions_;
};

bool PartRemesher::remeshable(int f) const {
  const Vec3 a = faceAreaVector(mesh_, f);
  const double len = a.norm();
  if (len == 0.0) return false;  // degenerate: nothing to project
  const double dn = frame_.d.dot(a) / len;
  return dn < options_.margin && std::abs(dn) > options_.verticalTolerance;
}

void PartRemesher::projectPart() {
  points_.assign(mesh_.V.size(), Vec2::Zero());
  for (const int f : partFaces_)
    for (const int v : mesh_.F[f]) points_[v] = frame_.project(mesh_.V[v]);
}

bool PartRemesher::run(const std::vector<int>& partFaces, const Progress& progress) {
  partFaces_ = partFaces;
  for (const int f : partFaces_)
    if (remeshable(f)) violating_.push_back(f);
  if (violating_.empty()) return false;
  projectPart();
  for (const int f : violating_) deleted_[f] = 1;

  // Round r checks every region grown r times; regions that pass stay as they
  // are, the others grow by one ring (merging where they meet).
  for (int round = 0;; ++round) {
    progress.checkCancel();
    regions_ = findRegions();
    for (Region& r : regions_) triangulate(r);
    checkOverlaps(regions_);
    bool pending = false, grew = false;
    for (Region& r : regions_)
      if (!r.ok) {
        pending = true;
        if (round < options_.maxRings && r.faces.size() < partFaces_.size()) grew = grow(r) || grew;
      }
    if (!pending || !grew) break;
  }
  for (Region& r : regions_)
    if (!r.ok) restore(r, r.reason);
  settle();
  points_ = {};  // parts stay alive until all are done: do not hold #V points each
  return true;
}

// Edge-connected components of the deleted faces of this part, ordered by
// their smallest face (deterministic).
std::vector<Region> PartRemesher::findRegions() {
  std::vector<int> list;
  for (const int f : partFaces_)
    if (deleted_[f]) list.push_back(f);
  std::vector<char> seen(list.size(), 0);
  auto position = [&](int f) { return std::lower_bound(list.begin(), list.end(), f) - list.begin(); };
  std::vector<Region> regions;
  std::vector<int> stack;
  for (size_t seed = 0; seed < list.size(); ++seed) {
    if (seen[seed]) continue;
    Region r;
    seen[seed] = 1;
    stack.assign(1, list[seed]);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      r.faces.push_back(f);
      for (const int g : topo_.faceNeighbors[f])
        if (inRegion(g) && !seen[position(g)]) {
          seen[position(g)] = 1;
          stack.push_back(g);
        }
    }
    std::sort(r.faces.begin(), r.faces.end());
    regions.push_back(std::move(r));
  }
  return regions;
}

// The boundary half-edge that follows (f, k) around its end vertex b: turn
// about b through the region's faces until an edge leaves the region. Tracing
// in this fan order splits a boundary that touches itself at a vertex into
// separate cycles, one per sector of the region at that vertex.
std::pair<int, int> PartRemesher::nextBoundaryEdge(int f, int k) const {
  const int b = mesh_.F[f][(k + 1) % 3];
  int edge = (k + 1) % 3;  // leaves b in f
  for (int guard = 0; guard < 1 << 20; ++guard) {
    const int g = topo_.faceNeighbors[f][edge];
    if (!inRegion(g)) return {f, edge};
    const int c = mesh_.F[f][(edge + 1) % 3];
    int j = 0;
    while (j < 3 && !(mesh_.F[g][j] == c && mesh_.F[g][(j + 1) % 3] == b)) ++j;
    if (j == 3) break;  // inconsistent orientation: cannot happen for a loaded mesh
    f = g;
    edge = (j + 1) % 3;
  }
  return {-1, -1};
}

// The region's boundary as vertex cycles, oriented like its faces.
bool PartRemesher::boundaryCycles(const Region& r, std::vector<std::vector<int>>& cycles, std::string& reason) const {
  std::vector<int> half;  // boundary half-edges as face * 3 + k, sorted
  for (const int f : r.faces)
    for (int k = 0; k < 3; ++k)
      if (!inRegion(topo_.faceNeighbors[f][k])) half.push_back(f * 3 + k);
  if (half.empty()) {
    reason = "the region is closed (no boundary)";
    return false;
  }
  std::vector<char> used(half.size(), 0);
  cycles.clear();
  for (size_t start = 0; start < half.size(); ++start) {
    if (used[start]) continue;
    std::vector<int> cycle;
    for (size_t h = start; !used[h];) {
      used[h] = 1;
      cycle.push_back(mesh_.F[half[h] / 3][half[h] % 3]);
      const auto [f, k] = nextBoundaryEdge(half[h] / 3, half[h] % 3);
      const auto it = std::lower_bound(half.begin(), half.end(), f * 3 + k);
      if (f < 0 || it == half.end() || *it != f * 3 + k) {
        reason = "its boundary is not closed";
        return false;
      }
      h = static_cast<size_t>(it - half.begin());
    }
    cycles.push_back(std::move(cycle));
  }
  return true;
}

// (a): the cycles are together simple in projection (they may share vertices,
// not cross), and no two different vertices project to the same point.
bool PartRemesher::polygonsAreUsable(const std::vector<std::vector<int>>& cycles, std::string& reason) const {
  std::vector<std::pair<Vec2, int>> pts;
  std::vector<std::array<int, 2>> segments;
  for (const auto& c : cycles)
    for (size_t i = 0; i < c.size(); ++i) {
      pts.emplace_back(points_[c[i]], c[i]);
      segments.push_back({c[i], c[(i + 1) % c.size()]});
    }
  std::sort(pts.begin(), pts.end(), [](const auto& p, const auto& q) {
    return std::tie(p.first.x(), p.first.y(), p.second) < std::tie(q.first.x(), q.first.y(), q.second);
  });
  for (size_t i = 1; i < pts.size(); ++i)
    if (pts[i].first == pts[i - 1].first && pts[i].second != pts[i - 1].second) {
      reason = "two of its boundary vertices project to the same point";
      return false;
    }
  if (!findIntersectingSegments(points_, segments).empty()) {
    reason = "its boundary is not simple in projection";
    return false;
  }
  return true;
}

// The new faces must close the hole exactly: every boundary edge used once in
// the region's own direction (so the patch is CCW seen from +d and consistent
// with the faces around it), every other edge by two new faces. This rejects
// clockwise or wrongly nested cycles.
bool patchMatchesCycles(const std::vector<Face>& tris, const std::vector<std::vector<int>>& cycles,
                        std::vector<std::array<int, 2>>& diagonals) {
  std::vector<std::array<int, 2>> boundary, inner;
  for (const auto& c : cycles)
    for (size_t i = 0; i < c.size(); ++i) boundary.push_back({c[i], c[(i + 1) % c.size()]});
  std::sort(boundary.begin(), boundary.end());
  std::vector<char> covered(boundary.size(), 0);
  for (const Face& t : tris)
    for (int k = 0; k < 3; ++k) {
      const std::array<int, 2> e = {t[k], t[(k + 1) % 3]};
      const auto it = std::lower_bound(boundary.begin(), boundary.end(), e);
      if (it != boundary.end() && *it == e) {
        if (covered[it - boundary.begin()]++) return false;
      } else if (std::binary_search(boundary.begin(), boundary.end(), std::array<int, 2>{e[1], e[0]})) {
        return false;  // a boundary edge used against the region's direction
      } else {
        inner.push_back(e);
      }
    }
  if (std::find(covered.begin(), covered.end(), 0) != covered.end()) return false;
  std::sort(inner.begin(), inner.end());
  if (std::adjacent_find(inner.begin(), inner.end()) != inner.end()) return false;
  diagonals.clear();
  for (const auto& e : inner) {
    if (!std::binary_search(inner.begin(), inner.end(), std::array<int, 2>{e[1], e[0]})) return false;
    if (e[0] < e[1]) diagonals.push_back(e);
  }
  return true;
}

// The interior vertices of a region (on none of its boundary cycles, so all
// their faces are in the region) that the new surface keeps at their own
// position: some face of their star is counter-clockwise in projection (they
// lie on a front-facing sheet, typically a ring the region grew by, not inside
// a flipped patch), and no other face of the region that could survive covers
// their projection at or above their height (the upper sheet of a fold
// survives, the sheets under it go). The triangulation then interpolates the
// heights of these vertices (Sec 6.4) instead of spanning the hole with a flat
// lid; any heights are valid, since every new face is counter-clockwise in the
// plane. Expected linear in the region: the cover test uses a uniform grid
// over the covering faces.
std::vector<int> PartRemesher::keptInteriorVertices(const Region& r, const std::vector<int>& boundaryVerts) const {
  std::vector<int> interior;
  for (const int f : r.faces)
    for (const int v : mesh_.F[f])
      if (!std::binary_search(boundaryVerts.begin(), boundaryVerts.end(), v)) interior.push_back(v);
  std::sort(interior.begin(), interior.end());
  interior.erase(std::unique(interior.begin(), interior.end()), interior.end());
  const auto onFrontSheet = [&](int v) {
    for (int j = adj_.faceStart[v]; j < adj_.faceStart[v + 1]; ++j) {
      const Face& t = mesh_.F[adj_.faces[j]];
      if (orientation2D(points_[t[0]], points_[t[1]], points_[t[2]]) > 0) return true;
    }
    return false;
  };
  interior.erase(std::remove_if(interior.begin(), interior.end(), [&](int v) { return !onFrontSheet(v); }),
                 interior.end());
  if (interior.empty()) return interior;
  // Only faces that could survive as they are cover a vertex: counter-clockwise,
  // all three corners on the boundary or candidates themselves. The faces of a
  // flipped patch go anyway and must not drop the vertices they fold over.
  const auto candidate = [&](int v) {
    return std::binary_search(boundaryVerts.begin(), boundaryVerts.end(), v) ||
           std::binary_search(interior.begin(), interior.end(), v);
  };
  std::vector<int> covering;
  for (const int f : r.faces) {
    const Face& t = mesh_.F[f];
    if (orientation2D(points_[t[0]], points_[t[1]], points_[t[2]]) > 0 && candidate(t[0]) && candidate(t[1]) &&
        candidate(t[2]))
      covering.push_back(f);
  }
  if (covering.empty()) return interior;

  // Uniform grid of about one covering face per cell.
  Vec2 lo = points_[mesh_.F[covering[0]][0]], hi = lo;
  for (const int f : covering)
    for (const int v : mesh_.F[f]) lo = lo.cwiseMin(points_[v]), hi = hi.cwiseMax(points_[v]);
  const int n = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(covering.size()))));
  const Vec2 size = (hi - lo).cwiseMax(Vec2::Constant(1e-300));
  const auto cell = [&](double x, double l, double s) { return std::clamp(static_cast<int>((x - l) / s * n), 0, n - 1); };
  std::vector<std::vector<int>> grid(static_cast<size_t>(n) * n);
  for (const int f : covering) {
    const Face& t = mesh_.F[f];
    Vec2 a = points_[t[0]].cwiseMin(points_[t[1]]).cwiseMin(points_[t[2]]);
    Vec2 b = points_[t[0]].cwiseMax(points_[t[1]]).cwiseMax(points_[t[2]]);
    for (int y = cell(a.y(), lo.y(), size.y()); y <= cell(b.y(), lo.y(), size.y()); ++y)
      for (int x = cell(a.x(), lo.x(), size.x()); x <= cell(b.x(), lo.x(), size.x()); ++x) grid[y * n + x].push_back(f);
  }
  const auto covered = [&](int v) {
    const Vec2& p = points_[v];
    const double h = frame_.height(mesh_.V[v]);
    for (const int f : grid[cell(p.y(), lo.y(), size.y()) * n + cell(p.x(), lo.x(), size.x())]) {
      const Face& t = mesh_.F[f];
      if (t[0] == v || t[1] == v || t[2] == v) continue;
      const Vec2 &a = points_[t[0]], &b = points_[t[1]], &c = points_[t[2]];
      // Counter-clockwise (see covering); closed test: p on an edge counts.
      if (orientation2D(a, b, p) < 0 || orientation2D(b, c, p) < 0 || orientation2D(c, a, p) < 0) continue;
      // Height of the face above p (barycentric in the plane).
      const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
      const double wb = ((p - a).x() * (c - a).y() - (p - a).y() * (c - a).x()) / area;
      const double wc = ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / area;
      const double ht = (1 - wb - wc) * frame_.height(mesh_.V[t[0]]) + wb * frame_.height(mesh_.V[t[1]]) +
                        wc * frame_.height(mesh_.V[t[2]]);
      if (!(ht < h)) return true;
    }
    return false;
  };
  interior.erase(std::remove_if(interior.begin(), interior.end(), covered), interior.end());
  // Points must be distinct from each other and from the boundary vertices
  // (the triangulation would merge them).
  std::vector<std::pair<Vec2, int>> pts;
  for (const int v : boundaryVerts) pts.emplace_back(points_[v], -1);
  for (const int v : interior) pts.emplace_back(points_[v], v);
  std::sort(pts.begin(), pts.end(), [](const auto& p, const auto& q) {
    return std::tie(p.first.x(), p.first.y(), p.second) < std::tie(q.first.x(), q.first.y(), q.second);
  });
  std::vector<int> kept;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (pts[i].second < 0) continue;
    const bool dupPrev = i > 0 && pts[i - 1].first == pts[i].first;
    const bool dupNext = i + 1 < pts.size() && pts[i + 1].first == pts[i].first;
    if (!dupPrev && !dupNext) kept.push_back(pts[i].second);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

void PartRemesher::triangulate(Region& r) const {
  r.ok = false;
  r.newFaces.clear();
  r.diagonals.clear();
  if (r.faces.size() >= partFaces_.size()) {
    r.reason = "fixing it would replace the whole part";
    return;
  }
  std::vector<std::vector<int>> cycles;
  if (!boundaryCycles(r, cycles, r.reason) || !polygonsAreUsable(cycles, r.reason)) return;
  std::vector<int> verts;
  for (const auto& c : cycles) verts.insert(verts.end(), c.begin(), c.end());
  std::sort(verts.begin(), verts.end());
  const size_t distinct = std::unique(verts.begin(), verts.end()) - verts.begin();
  verts.resize(distinct);
  // Sec 6.4: the new surface interpolates the heights of the region's interior
  // vertices that already lie on a height field (keptInteriorVertices); only
  // where that triangulation does not close the hole exactly (a kept point on
  // a boundary segment) does the region fall back to its boundary vertices.
  const std::vector<int> interior = keptInteriorVertices(r, verts);
  for (int attempt = interior.empty() ? 1 : 0; attempt < 2 && r.newFaces.empty(); ++attempt) {
    try {
      r.newFaces = triangulateCycles(cycles, points_, distinct, attempt == 0 ? interior : std::vector<int>{});
    } catch (const std::exception&) {
      r.newFaces.clear();
    }
    if (!r.newFaces.empty() && !patchMatchesCycles(r.newFaces, cycles, r.diagonals)) r.newFaces.clear();
  }
  if (r.newFaces.empty()) {
    r.newFaces.clear();
    r.reason = "its boundary does not bound a region in projection (clockwise or nested wrongly)";
    return;
  }
  // New edges inside the polygons must not exist already, or the mesh would
  // become non-manifold there (typically a one-face notch of the neighbouring
  // part: the ear it cuts off would double that face). Such a diagonal is
  // flipped where its quadrilateral is convex in projection.
  for (int pass = 0; pass < 8; ++pass) {
    bool blockedAny = false, flipped = false;
    for (const auto& e : r.diagonals)
      if (edgeIsKept(r, e[0], e[1])) {
        blockedAny = true;
        flipped = flipDiagonal(r, e[0], e[1]) || flipped;
      }
    if (!blockedAny) {
      r.ok = true;
      return;
    }
    if (!flipped || !patchMatchesCycles(r.newFaces, cycles, r.diagonals)) break;
  }
  r.newFaces.clear();
  r.diagonals.clear();
  r.reason = "a new edge would duplicate an existing one";
}

// An existing edge (a, b) that stays: some face outside region r keeps it
// (conservative: it does not depend on what other regions do).
bool PartRemesher::edgeIsKept(const Region& r, int a, int b) const {
  const int e = adj_.findEdge(a, b);
  if (e < 0) return false;
  const auto& ef = topo_.edgeFaces[e];
  const auto inR = [&](int f) { return f >= 0 && std::binary_search(r.faces.begin(), r.faces.end(), f); };
  return !(inR(ef[0]) && inR(ef[1]));
}

// Replaces the new faces (a, b, x), (b, a, y) by (a, y, x), (y, b, x) when
// that keeps both counter-clockwise and (x, y) is a usable new edge.
bool PartRemesher::flipDiagonal(Region& r, int a, int b) const {
  int fi = -1, fj = -1, x = -1, y = -1;
  for (size_t t = 0; t < r.newFaces.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Face& f = r.newFaces[t];
      if (f[k] == a && f[(k + 1) % 3] == b) fi = static_cast<int>(t), x = f[(k + 2) % 3];
      if (f[k] == b && f[(k + 1) % 3] == a) fj = static_cast<int>(t), y = f[(k + 2) % 3];
    }
  if (fi < 0 || fj < 0) return false;
  if (orientation2D(points_[a], points_[y], points_[x]) <= 0 || orientation2D(points_[y], points_[b], points_[x]) <= 0)
    return false;
  if (edgeIsKept(r, x, y)) return false;
  for (const Face& f : r.newFaces)
    for (int k = 0; k < 3; ++k)
      if ((f[k] == x && f[(k + 1) % 3] == y) || (f[k] == y && f[(k + 1) % 3] == x)) return false;
  r.newFaces[fi] = {a, y, x};
  r.newFaces[fj] = {y, b, x};
  return true;
}

// (b): the new faces may overlap neither a remaining face of the part nor the
// new faces of another region in projection.
void PartRemesher::checkOverlaps(std::vector<Region>& regions) const {
  std::vector<Face> query, against;
  std::vector<int> owner;
  for (size_t i = 0; i < regions.size(); ++i)
    for (const Face& t : regions[i].newFaces) {
      query.push_back(t);
      owner.push_back(static_cast<int>(i));
    }
  if (query.empty()) return;
  for (const int f : partFaces_)
    if (!deleted_[f]) against.push_back(mesh_.F[f]);
  for (const int q : trianglesOverlappingAny(points_, query, against)) {
    Region& r = regions[owner[q]];
    r.ok = false;
    r.reason = "other faces of the part overlap it in projection";
  }
  for (const auto& [a, b] : findOverlappingTriangles(points_, query))
    if (owner[a] != owner[b])
      for (const int i : {owner[a], owner[b]}) {
        regions[i].ok = false;
        regions[i].reason = "it overlaps another remeshed region in projection";
      }
  for (Region& r : regions)
    if (!r.ok) r.newFaces.clear(), r.diagonals.clear();
}

// One ring: every face of the part sharing a vertex with the region.
bool PartRemesher::grow(Region& r) {
  bool grew = false;
  for (const int f : r.faces)
    for (const int v : mesh_.F[f])
      for (int j = adj_.faceStart[v]; j < adj_.faceStart[v + 1]; ++j) {
        const int g = adj_.faces[j];
        if (facePart_[g] == part_ && !deleted_[g]) deleted_[g] = grew = 1;
      }
  return grew;
}

void PartRemesher::restore(Region& r, const std::string& reason) {
  for (const int f : r.faces) deleted_[f] = 0;
  r.ok = false;
  r.reason = reason;
  r.newFaces.clear();
  r.diagonals.clear();
}

// Restored faces are back in the part: regions that now overlap them fail too
// (restoring only ever adds faces, so this ends).
void PartRemesher::settle() {
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<Face> query, against;
    std::vector<int> owner;
    for (size_t i = 0; i < regions_.size(); ++i)
      if (regions_[i].ok)
        for (const Face& t : regions_[i].newFaces) query.push_back(t), owner.push_back(static_cast<int>(i));
    for (const Region& r : regions_)
      if (!r.ok)
        for (const int f : r.faces) against.push_back(mesh_.F[f]);
    if (query.empty() || against.empty()) return;
    for (const int q : trianglesOverlappingAny(points_, query, against))
      if (regions_[owner[q]].ok) {
        restore(regions_[owner[q]], "a region next to it could not be fixed and overlaps it in projection");
        changed = true;
      }
  }
}

void PartRemesher::fail(size_t region, const std::string& reason) {
  restore(regions_[region], reason);
  projectPart();
  settle();
  points_ = {};
}

std::vector<std::string> PartRemesher::failureLines() const {
  std::vector<std::string> lines;
  for (const Region& r : regions_) {
    if (r.ok) continue;
    int count = 0;
    Vec3 centre = Vec3::Zero();
    for (const int f : r.faces)
      if (std::binary_search(violating_.begin(), violating_.end(), f)) {
        ++count;
        centre += (mesh_.V[mesh_.F[f][0]] + mesh_.V[mesh_.F[f][1]] + mesh_.V[mesh_.F[f][2]]) / 3.0;
      }
    if (count == 0) continue;
    centre /= count;
    char where[96];
    std::snprintf(where, sizeof where, " violating faces near (%.4g, %.4g, %.4g)", centre.x(), centre.y(), centre.z());
    lines.push_back("part " + std::to_string(part_) + ": " + std::to_string(count) + where +
                    " could not be remeshed: " + r.reason);
  }
  return lines;
}

void validateInput(const TriMesh& mesh, const MeshTopology& topo, const std::vector<int>& facePart,
                   const std::vector<Vec3>& partDirection) {
  if (facePart.size() != mesh.F.size())
    throw InputError("remeshHeightField: facePart has " + std::to_string(facePart.size()) + " entries for " +
                     std::to_string(mesh.F.size()) + " faces");
  if (topo.faceNeighbors.size() != mesh.F.size())
    throw InputError("remeshHeightField: topology does not belong to the mesh");
  for (size_t f = 0; f < facePart.size(); ++f)
    if (facePart[f] < 0 || facePart[f] >= static_cast<int>(partDirection.size()))
      throw InputError("remeshHeightField: face " + std::to_string(f) + " has part " + std::to_string(facePart[f]) +
                       ", but there are " + std::to_string(partDirection.size()) + " part directions");
  for (size_t p = 0; p < partDirection.size(); ++p)
    if (!partDirection[p].allFinite() || partDirection[p].norm() == 0.0)
      throw InputError("remeshHeightField: part " + std::to_string(p) + " has no valid direction");
}

// New edges of regions in different parts can coincide (both ends on both
// polygons); the region of the later part then gives way.
void resolveCrossPartEdges(std::vector<std::unique_ptr<PartRemesher>>& parts) {
  std::vector<std::tuple<int, int, size_t, size_t>> all;  // (a, b, part slot, region)
  for (size_t p = 0; p < parts.size(); ++p)
    for (size_t i = 0; i < parts[p]->regions().size(); ++i)
      if (parts[p]->regions()[i].ok)
        for (const auto& e : parts[p]->regions()[i].diagonals) all.emplace_back(e[0], e[1], p, i);
  std::sort(all.begin(), all.end());
  for (size_t i = 1; i < all.size(); ++i) {
    const auto& [a0, b0, p0, r0] = all[i - 1];
    const auto& [a1, b1, p1, r1] = all[i];
    if (a0 == a1 && b0 == b1 && p0 != p1 && parts[p0]->regions()[r0].ok && parts[p1]->regions()[r1].ok)
      parts[p1]->fail(r1, "its new edge " + std::to_string(a1) + "-" + std::to_string(b1) +
                              " would also be created by a neighbouring part");
  }
}

}  // namespace

RemeshResult remeshHeightField(const TriMesh& deformed, const MeshTopology& topo, const std::vector<int>& facePart,
                               const std::vector<Vec3>& partDirection, const RemeshOptions& options,
                               const Progress& progress) {
  validateInput(deformed, topo, facePart, partDirection);
  progress.report("remeshing", 0.0);
  const int numParts = static_cast<int>(partDirection.size());
  std::vector<std::vector<int>> partFaces(numParts);
  for (int f = 0; f < deformed.numFaces(); ++f) partFaces[facePart[f]].push_back(f);
  const Adjacency adj(deformed, topo);
  std::vector<char> deleted(deformed.F.size(), 0);
  std::vector<std::unique_ptr<PartRemesher>> parts(numParts);
  std::vector<char> active(numParts, 0);
  tbb::parallel_for(0, numParts, [&](int p) {
    progress.checkCancel();
    parts[p] = std::make_unique<PartRemesher>(deformed, topo, adj, facePart, p, partDirection[p], options, deleted);
    active[p] = parts[p]->run(partFaces[p], progress);
  });
  std::vector<std::unique_ptr<PartRemesher>> used;
  for (int p = 0; p < numParts; ++p)
    if (active[p]) used.push_back(std::move(parts[p]));
  resolveCrossPartEdges(used);

  RemeshResult result;
  std::vector<int> vertexUse(deformed.V.size(), 0), newId(deformed.V.size(), -1);
  for (int f = 0; f < deformed.numFaces(); ++f) {
    for (const int v : deformed.F[f]) vertexUse[v] |= 1;  // used in the input
    if (deleted[f]) {
      ++result.removedFaces;
      continue;
    }
    result.mesh.F.push_back(deformed.F[f]);
    result.facePart.push_back(facePart[f]);
    result.sourceFace.push_back(f);
  }
  for (const auto& part : used) {
    const std::vector<std::string> lines = part->failureLines();
    result.failures.insert(result.failures.end(), lines.begin(), lines.end());
    if (!lines.empty()) result.failedParts.push_back(part->part());
    for (const Region& r : part->regions())
      if (r.ok) {
        ++result.remeshedRegions;
        for (const Face& t : r.newFaces) {
          result.mesh.F.push_back(t);
          result.facePart.push_back(facePart[r.faces.front()]);
          result.sourceFace.push_back(-1);
          ++result.addedFaces;
        }
      }
  }
  // Compact: drop the vertices that only deleted faces used.
  for (const Face& t : result.mesh.F)
    for (const int v : t) vertexUse[v] |= 2;
  for (int v = 0; v < deformed.numVertices(); ++v)
    if (vertexUse[v] != 1) {
      newId[v] = result.mesh.numVertices();
      result.mesh.V.push_back(deformed.V[v]);
      result.sourceVertex.push_back(v);
    }
  for (Face& t : result.mesh.F)
    for (int& v : t) v = newId[v];
  for (int f = 0; f < result.mesh.numFaces(); ++f) {
    const Vec3 a = faceAreaVector(result.mesh, f);
    const double dn = partDirection[result.facePart[f]].normalized().dot(a);
    result.violatingFaces += dn <= 0.0 && std::abs(dn) > options.verticalTolerance * a.norm();
  }
  progress.report("remeshing", 1.0);
  return result;
}

}  // namespace parting
