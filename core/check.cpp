#include "core/check.h"

#include "core/errors.h"
#include "core/mesh_io.h"
#include "core/mill_check.h"
#include "core/mold_check.h"
#include "core/overlap.h"
#include "core/print_check.h"
#include "core/projection.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/convex_hull_2.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>
#include <tuple>
#include <unordered_map>

namespace parting {

namespace {

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

std::string fmt(const Vec3& p) { return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ", " + fmt(p.z()) + ")"; }

Vec3 centroid(const TriMesh& m, int f) { return (m.V[m.F[f][0]] + m.V[m.F[f][1]] + m.V[m.F[f][2]]) / 3.0; }

CheckItem failed(const std::string& name, int violations, const std::string& detail) {
  return {name, false, detail, violations};
}

CheckItem skippedItem(const std::string& name, const std::string& why) {
  CheckItem item{name, true, why};
  item.skipped = true;
  return item;
}

}  // namespace

// ---------------------------------------------------------------- C1, C2

CheckItem checkC1(const TriMesh& part, const Vec3& dIn, double tol) {
  if (!(dIn.norm() > 0.0)) return failed("C1", 1, "direction is zero");
  const Vec3 d = dIn.normalized();
  int count = 0, worst = -1;
  double worstValue = 0.0;
  for (int f = 0; f < part.numFaces(); ++f) {
    const Vec3 n = faceAreaVector(part, f);
    const double dn = d.dot(n), len = n.norm();
    // Sec 3 (C1), relative to |n| so the test does not depend on the face size;
    // a degenerate face (n = 0) passes, it faces every direction.
    if (dn >= -tol * len) continue;
    ++count;
    if (worst < 0 || dn / len < worstValue) worst = f, worstValue = dn / len;
  }
  if (count == 0) return {"C1", true, "all " + std::to_string(part.numFaces()) + " faces face d"};
  return failed("C1", count,
                std::to_string(count) + " faces with d.n < 0; worst face " + std::to_string(worst) + " at " +
                    fmt(centroid(part, worst)) + ", d.n/|n| = " + fmt(worstValue));
}

CheckItem checkC2(const TriMesh& part, const Vec3& dIn, double tol) {
  if (!(dIn.norm() > 0.0)) return failed("C2", 1, "direction is zero");
  const Vec3 d = dIn.normalized();
  const ProjectionFrame frame = makeFrame(d);
  std::vector<Vec2> points(part.V.size());
  for (size_t i = 0; i < points.size(); ++i) points[i] = frame.project(part.V[i]);
  // Vertical faces (see check.h) are left out; `tested` maps back to part faces.
  std::vector<Face> faces;
  std::vector<int> tested;
  faces.reserve(part.F.size());
  tested.reserve(part.F.size());
  for (int f = 0; f < part.numFaces(); ++f) {
    const Vec3 n = faceAreaVector(part, f);
    if (std::abs(d.dot(n)) <= tol * n.norm()) continue;
    faces.push_back(part.F[f]);
    tested.push_back(f);
  }
  // Sec 3 (C2): with (C1) a part is a height field iff its projection is
  // injective, i.e. no two faces overlap with positive area (exact predicates).
  const auto pairs = findOverlappingTriangles(points, faces);
  if (pairs.empty()) return {"C2", true, "projection along d is injective"};
  const int f = tested[pairs.front().first], g = tested[pairs.front().second];
  return failed("C2", static_cast<int>(pairs.size()),
                std::to_string(pairs.size()) + " overlapping face pairs in the projection; first: faces " +
                    std::to_string(f) + " at " + fmt(centroid(part, f)) + " and " + std::to_string(g) + " at " +
                    fmt(centroid(part, g)));
}

// ---------------------------------------------------------------- C3

namespace {

using CoordKey = std::array<double, 3>;

struct CoordHash {
  size_t operator()(const CoordKey& p) const {
    uint64_t h = 0x9e3779b97f4a7c15ull;
    for (double x : p) {
      uint64_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      h ^= bits + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    }
    return static_cast<size_t>(h);
  }
};

// Exact coordinates as a key; -0.0 and +0.0 are the same point.
CoordKey coordKey(const Vec3& p) { return {p.x() + 0.0, p.y() + 0.0, p.z() + 0.0}; }

struct HalfEdgeRecord {
  uint64_t key;  // (min global vertex, max global vertex)
  int part, face, corner;
  bool operator<(const HalfEdgeRecord& o) const {
    return std::tie(key, part, face, corner) < std::tie(o.key, o.part, o.face, o.corner);
  }
};

}  // namespace

std::vector<PartSeam> findPartSeams(const std::vector<TriMesh>& parts) {
  // Part files are re-indexed separately, so vertices are matched across files
  // by their exact coordinates (they are written with %.17g).
  size_t totalVertices = 0, totalFaces = 0;
  for (const TriMesh& m : parts) totalVertices += m.V.size(), totalFaces += m.F.size();
  std::unordered_map<CoordKey, int, CoordHash> ids;
  ids.reserve(totalVertices);
  std::vector<HalfEdgeRecord> records;
  records.reserve(totalFaces * 3);
  std::vector<int> global;
  for (int p = 0; p < static_cast<int>(parts.size()); ++p) {
    const TriMesh& m = parts[p];
    global.resize(m.V.size());
    for (size_t i = 0; i < m.V.size(); ++i)
      global[i] = ids.emplace(coordKey(m.V[i]), static_cast<int>(ids.size())).first->second;
    for (int f = 0; f < m.numFaces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const uint64_t a = global[m.F[f][k]], b = global[m.F[f][(k + 1) % 3]];
        if (a != b) records.push_back({std::min(a, b) << 32 | std::max(a, b), p, f, k});
      }
  }
  std::sort(records.begin(), records.end());
  std::vector<PartSeam> seams;
  for (size_t i = 0; i < records.size();) {
    size_t j = i + 1;
    while (j < records.size() && records[j].key == records[i].key) ++j;
    for (size_t x = i; x < j; ++x)
      for (size_t y = x + 1; y < j; ++y)
        if (records[x].part != records[y].part)
          seams.push_back({{records[x].part, records[y].part},
                           {records[x].face, records[y].face},
                           {records[x].corner, records[y].corner},
                           j - i > 2});
    i = j;
  }
  return seams;
}

Vec3 seamTangent(const TriMesh& mesh, int f, int corner) {
  // Eq. 2: t = n x (v_j1 - v_j2) for edge (j1, j2) in the face's winding order.
  const Vec3 n = faceAreaVector(mesh, f);
  const Vec3 e = mesh.V[mesh.F[f][corner]] - mesh.V[mesh.F[f][(corner + 1) % 3]];
  const Vec3 t = n.cross(e);
  const double len = t.norm();
  return len > 0.0 ? Vec3(t / len) : Vec3::Zero();
}

std::vector<CheckItem> checkC3(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                               const std::vector<PartSeam>& seams, double tol) {
  const size_t n = parts.size();
  std::vector<int> count(n, 0);
  std::vector<std::string> first(n);
  std::vector<int> seamCount(n, 0);
  for (const PartSeam& s : seams) {
    const int k = s.part[0], l = s.part[1];
    ++seamCount[k], ++seamCount[l];
    // Eq. 4: each side's tangent against the *other* side's direction, so that
    // removing a piece along its direction does not push into its neighbour.
    const double a = directions[l].normalized().dot(seamTangent(parts[k], s.face[0], s.corner[0]));
    const double b = directions[k].normalized().dot(seamTangent(parts[l], s.face[1], s.corner[1]));
    if (!s.nonManifold && a >= -tol && b >= -tol) continue;
    const TriMesh& m = parts[k];
    const Vec3 p0 = m.V[m.F[s.face[0]][s.corner[0]]], p1 = m.V[m.F[s.face[0]][(s.corner[0] + 1) % 3]];
    const std::string where = "edge " + fmt(p0) + "-" + fmt(p1) + " between part " + std::to_string(k) +
                              " face " + std::to_string(s.face[0]) + " and part " + std::to_string(l) + " face " +
                              std::to_string(s.face[1]) +
                              (s.nonManifold ? ": edge has more than two faces"
                                             : ": d_l.t_k = " + fmt(a) + ", d_k.t_l = " + fmt(b));
    for (int side : {k, l})
      if (count[side]++ == 0) first[side] = where;
  }
  std::vector<CheckItem> items(n);
  for (size_t p = 0; p < n; ++p)
    items[p] = count[p] == 0 ? CheckItem{"C3", true, std::to_string(seamCount[p]) + " seam edges satisfy Eq. 4"}
                             : failed("C3", count[p],
                                      std::to_string(count[p]) + " seam edges interlock (Eq. 4); first: " + first[p]);
  return items;
}

std::vector<CheckItem> checkC3(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions, double tol) {
  return checkC3(parts, directions, findPartSeams(parts), tol);
}

// ---------------------------------------------------------------- C4

namespace {

using HullKernel = CGAL::Exact_predicates_inexact_constructions_kernel;

// Convex hull with exact orientation predicates: strictly convex, CCW, so the
// caliper pointers below advance monotonically.
std::vector<Vec2> convexHull(const std::vector<Vec2>& points) {
  std::vector<HullKernel::Point_2> in, out;
  in.reserve(points.size());
  for (const Vec2& p : points) in.emplace_back(p.x(), p.y());
  CGAL::convex_hull_2(in.begin(), in.end(), std::back_inserter(out));
  std::vector<Vec2> hull;
  hull.reserve(out.size());
  for (const auto& p : out) hull.emplace_back(p.x(), p.y());
  return hull;
}

Vec2 dirAt(double angle) { return {std::cos(angle), std::sin(angle)}; }

// Extents of the hull along the directions at `angle` and `angle + pi/2`.
Vec2 extentsAt(const std::vector<Vec2>& hull, double angle) {
  const Vec2 u = dirAt(angle), v = dirAt(angle + M_PI / 2);
  double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
  for (const Vec2& p : hull) {
    u0 = std::min(u0, p.dot(u)), u1 = std::max(u1, p.dot(u));
    v0 = std::min(v0, p.dot(v)), v1 = std::max(v1, p.dot(v));
  }
  return {u1 - u0, v1 - v0};
}

// Rotating caliper: index of the hull vertex maximizing p.dir, advanced from
// `start` (the maximizer for a slightly smaller angle).
int advanceSupport(const std::vector<Vec2>& hull, int start, const Vec2& dir) {
  const int h = static_cast<int>(hull.size());
  int i = start;
  for (int step = 0; step < h && hull[(i + 1) % h].dot(dir) > hull[i].dot(dir); ++step) i = (i + 1) % h;
  return i;
}

struct Interval {
  double lo, hi;
};

// Within [a, b] (midpoint m) the width along dirAt(theta + beta) is D.dirAt(theta + beta)
// = L cos(theta - c) for the fixed antipodal pair D. Returns where it is <= limit:
// up to two sub-intervals, each touching an end (a cosine is concave near its peak).
int feasibleWidth(const Vec2& D, double beta, double a, double b, double limit, Interval out[2]) {
  const double L = D.norm();
  if (L <= limit) return out[0] = {a, b}, 1;
  const double m = 0.5 * (a + b);
  const double offset = std::atan2(-D.dot(dirAt(m + beta + M_PI / 2)), D.dot(dirAt(m + beta)));
  const double c = m - offset;  // where the width peaks at L (|offset| < pi/2 since the width is > 0 at m)
  const double delta = std::acos(limit / L);
  int n = 0;
  if (a <= c - delta) out[n++] = {a, std::min(b, c - delta)};
  if (c + delta <= b) out[n++] = {std::max(a, c + delta), b};
  return n;
}

}  // namespace

BoxFit fitBuildVolume(const std::vector<Vec3>& points, const Vec3& d, const Vec3& volume, double tol) {
  BoxFit fit;
  if (points.empty()) return fit.fits = true, fit;
  const ProjectionFrame frame = makeFrame(d);
  std::vector<Vec2> projected(points.size());
  double h0 = INFINITY, h1 = -INFINITY;
  for (size_t i = 0; i < points.size(); ++i) {
    projected[i] = frame.project(points[i]);
    h0 = std::min(h0, frame.height(points[i])), h1 = std::max(h1, frame.height(points[i]));
  }
  const std::vector<Vec2> hull = convexHull(projected);
  const double W = volume.x() * (1 + tol), H = volume.y() * (1 + tol), Z = volume.z() * (1 + tol);
  const int h = static_cast<int>(hull.size());
  // Events: hull-edge orientations mod pi/2, over [0, pi) (theta + pi/2 swaps
  // the roles of X and Y, so this range covers both assignments).
  std::vector<double> events = {0.0, M_PI};
  for (int i = 0; h > 1 && i < h; ++i) {
    const Vec2 e = hull[(i + 1) % h] - hull[i];
    const double a = std::fmod(std::atan2(e.y(), e.x()) + 2 * M_PI, M_PI / 2);
    events.push_back(a), events.push_back(a + M_PI / 2);
  }
  std::sort(events.begin(), events.end());
  std::array<int, 4> support{0, 0, 0, 0};  // max along u, v, -u, -v
  for (int s = 0; s < 4; ++s)
    for (int i = 0; i < h; ++i)
      if (hull[i].dot(dirAt(events[1] / 2 + s * M_PI / 2)) > hull[support[s]].dot(dirAt(events[1] / 2 + s * M_PI / 2)))
        support[s] = i;
  double bestExcess = INFINITY;
  for (size_t e = 0; e + 1 < events.size() && !fit.fits; ++e) {
    const double a = events[e], b = events[e + 1];
    if (!(b > a)) continue;
    const double m = 0.5 * (a + b);
    for (int s = 0; s < 4; ++s) support[s] = advanceSupport(hull, support[s], dirAt(m + s * M_PI / 2));
    const Vec2 Du = hull[support[0]] - hull[support[2]], Dv = hull[support[1]] - hull[support[3]];
    Interval iu[2], iv[2];
    const int nu = feasibleWidth(Du, 0.0, a, b, W, iu), nv = feasibleWidth(Dv, M_PI / 2, a, b, H, iv);
    for (int x = 0; x < nu && !fit.fits; ++x)
      for (int y = 0; y < nv && !fit.fits; ++y) {
        const double lo = std::max(iu[x].lo, iv[y].lo), hi = std::min(iu[x].hi, iv[y].hi);
        if (lo <= hi) fit.fits = true, fit.angle = 0.5 * (lo + hi);
      }
    // For the report when nothing fits: the midpoint closest to fitting.
    const double excess = std::max(Du.dot(dirAt(m)) / W, Dv.dot(dirAt(m + M_PI / 2)) / H);
    if (!fit.fits && excess < bestExcess) bestExcess = excess, fit.angle = m;
  }
  const Vec2 ext = extentsAt(hull, fit.angle);
  fit.extent = {ext.x(), ext.y(), h1 - h0};
  fit.fits = fit.fits && fit.extent.z() <= Z;
  return fit;
}

CheckItem checkC4(const TriMesh& part, const Vec3& d, const Vec3& volume, double tol) {
  if (!(d.norm() > 0.0)) return failed("C4", 1, "direction is zero");
  const BoxFit fit = fitBuildVolume(part.V, d, volume, tol);
  const std::string sizes = fmt(fit.extent.x()) + " x " + fmt(fit.extent.y()) + " x " + fmt(fit.extent.z()) +
                            " (along d) in " + fmt(volume.x()) + " x " + fmt(volume.y()) + " x " + fmt(volume.z());
  const std::string angle = fmt(fit.angle * 180.0 / M_PI) + " deg about d";
  if (fit.fits) return {"C4", true, "fits at " + angle + ": " + sizes};
  if (fit.extent.z() > volume.z() * (1 + tol))
    return failed("C4", 1, "extent along d " + fmt(fit.extent.z()) + " > " + fmt(volume.z()));
  return failed("C4", 1, "no rotation about d fits; closest at " + angle + ": " + sizes);
}

// ---------------------------------------------------------------- connected

CheckItem checkConnected(const TriMesh& part) {
  const int nf = part.numFaces();
  if (nf == 0) return failed("connected", 1, "the part has no faces");
  // Union-find over faces sharing an edge (by vertex ids within the file).
  std::vector<int> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int f) {
    while (parent[f] != f) f = parent[f] = parent[parent[f]];
    return f;
  };
  std::vector<std::pair<uint64_t, int>> edges;
  edges.reserve(static_cast<size_t>(nf) * 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = static_cast<uint32_t>(part.F[f][k]), b = static_cast<uint32_t>(part.F[f][(k + 1) % 3]);
      edges.emplace_back(std::min(a, b) << 32 | std::max(a, b), f);
    }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 1; i < edges.size(); ++i)
    if (edges[i].first == edges[i - 1].first) parent[root(edges[i].second)] = root(edges[i - 1].second);
  std::vector<int> size(nf, 0);
  int components = 0, other = -1;
  for (int f = 0; f < nf; ++f) {
    if (size[root(f)]++ == 0) ++components;
    if (other < 0 && root(f) != root(0)) other = f;
  }
  if (components == 1) return {"connected", true, "one edge-connected piece"};
  return failed("connected", components - 1,
                std::to_string(components) + " edge-connected pieces; face 0 at " + fmt(centroid(part, 0)) +
                    " and face " + std::to_string(other) + " at " + fmt(centroid(part, other)) +
                    " are in different pieces");
}

// ---------------------------------------------------------------- Hausdorff

namespace {

using DistKernel = CGAL::Simple_cartesian<double>;
using DistTriangle = DistKernel::Triangle_3;
using DistPrimitive = CGAL::AABB_triangle_primitive<DistKernel, std::vector<DistTriangle>::const_iterator>;
using DistTree = CGAL::AABB_tree<CGAL::AABB_traits<DistKernel, DistPrimitive>>;

Vec3 toVec3(const DistKernel::Point_3& p) { return {p.x(), p.y(), p.z()}; }

// Squared distance from p to triangle abc by its Voronoi regions (Ericson,
// Real-Time Collision Detection, 5.1.5): a few dot products, no constructions.
double squaredDistanceToTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a, bp = p - b, cp = p - c;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap), d3 = ab.dot(bp), d4 = ac.dot(bp), d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (ap - d1 / (d1 - d3) * ab).squaredNorm();
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (ap - d2 / (d2 - d6) * ac).squaredNorm();
  if (va <= 0 && d4 >= d3 && d5 >= d6) return (bp - (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b)).squaredNorm();
  const double denom = 1.0 / (va + vb + vc);
  return (ap - ab * (vb * denom) - ac * (vc * denom)).squaredNorm();
}

// Traversal traits for CGAL's AABB tree: nearest-first descent (the closer
// child box first), pruning boxes farther than the best distance so far. About
// 1.5x faster than AABB_tree::closest_point and needs no KD-tree of hints.
struct NearestTraits {
  using Priority = double;
  Vec3 query;
  double best = INFINITY;  // squared distance

  bool go_further() const { return true; }
  void intersection(const DistKernel::Point_3&, const DistPrimitive& primitive) {
    const DistTriangle& t = *primitive.id();
    best = std::min(best, squaredDistanceToTriangle(query, toVec3(t[0]), toVec3(t[1]), toVec3(t[2])));
  }
  double boxDistance(const CGAL::Bbox_3& box) const {
    double d = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double e = std::max({box.min(i) - query[i], query[i] - box.max(i), 0.0});
      d += e * e;
    }
    return d;
  }
  template <class Node>
  bool do_intersect(const DistKernel::Point_3&, const Node& node) const {
    return boxDistance(node.bbox()) < best;
  }
  template <class Node>
  std::pair<bool, double> do_intersect_with_priority(const DistKernel::Point_3&, const Node& node) const {
    const double d = boxDistance(node.bbox());
    return {d < best, -d};
  }
};

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

double unitRandom(uint64_t& state) { return (splitmix64(state++) >> 11) * 0x1.0p-53; }

// 63-bit Morton code of p in the box [lo, lo + size]: sorting queries by it
// makes consecutive queries visit the same tree nodes (4x fewer cache misses).
uint64_t mortonCode(const Vec3& p, const Vec3& lo, const Vec3& size) {
  uint64_t code = 0;
  for (int i = 0; i < 3; ++i) {
    const double t = size[i] > 0.0 ? (p[i] - lo[i]) / size[i] : 0.0;
    uint64_t x = static_cast<uint64_t>(std::clamp(t, 0.0, 1.0) * 2097151.0);  // 21 bits
    x = (x | x << 32) & 0x1f00000000ffffull, x = (x | x << 16) & 0x1f0000ff0000ffull;
    x = (x | x << 8) & 0x100f00f00f00f00full, x = (x | x << 4) & 0x10c30c30c30c30c3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    code |= x << i;
  }
  return code;
}

// The query points on `from`: `samples` area-weighted points, stratified in
// face order (sample i falls in the i-th equal-area slice, at a position from
// its own random stream (seed, i)), then every vertex; sorted along a Morton
// curve. Independent of the thread count.
std::vector<Vec3> samplePoints(const TriMesh& from, int samples, uint64_t seed) {
  std::vector<double> cumulative(from.F.size());
  double total = 0.0;
  for (int f = 0; f < from.numFaces(); ++f) cumulative[f] = total += faceArea(from, f);
  if (!(total > 0.0)) samples = 0;
  std::vector<Vec3> points(static_cast<size_t>(samples) + from.V.size());
  tbb::parallel_for(0, samples, [&](int i) {
    uint64_t state = splitmix64(seed ^ (static_cast<uint64_t>(i) * 0x2545f4914f6cdd1dull));
    const double pick = (i + unitRandom(state)) / samples * total;
    const int f = std::min<int>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
                                from.numFaces() - 1);
    const double r = std::sqrt(unitRandom(state)), s = unitRandom(state);
    const Face& t = from.F[f];
    points[i] = (1 - r) * from.V[t[0]] + r * (1 - s) * from.V[t[1]] + r * s * from.V[t[2]];
  });
  std::copy(from.V.begin(), from.V.end(), points.begin() + samples);
  const auto box = boundingBox(from);
  std::vector<std::pair<uint64_t, int>> order(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    order[i] = {mortonCode(points[i], box[0], box[1] - box[0]), static_cast<int>(i)};
  std::sort(order.begin(), order.end());
  std::vector<Vec3> sorted(points.size());
  for (size_t i = 0; i < order.size(); ++i) sorted[i] = points[order[i].second];
  return sorted;
}

// Max over the query points of `from` of the distance to the surface in `to`.
double oneSidedHausdorff(const TriMesh& from, const DistTree& to, int samples, uint64_t seed) {
  const std::vector<Vec3> points = samplePoints(from, samples, seed);
  const double squared = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, points.size(), 256), 0.0,
      [&](const tbb::blocked_range<size_t>& range, double best) {
        for (size_t i = range.begin(); i < range.end(); ++i) {
          NearestTraits traits;
          traits.query = points[i];
          to.traversal_with_priority(DistKernel::Point_3(points[i].x(), points[i].y(), points[i].z()), traits);
          best = std::max(best, traits.best);
        }
        return best;
      },
      [](double x, double y) { return std::max(x, y); });
  return std::sqrt(squared);
}

std::vector<DistTriangle> distTriangles(const TriMesh& m) {
  std::vector<DistTriangle> tris;
  tris.reserve(m.F.size());
  for (const Face& f : m.F) {
    auto pt = [&](int i) { return DistKernel::Point_3(m.V[i].x(), m.V[i].y(), m.V[i].z()); };
    DistTriangle t(pt(f[0]), pt(f[1]), pt(f[2]));
    if (!t.is_degenerate()) tris.push_back(t);  // a zero-area face adds no surface
  }
  return tris;
}

}  // namespace

double hausdorffDistance(const TriMesh& a, const TriMesh& b, int samples) {
  const std::vector<DistTriangle> ta = distTriangles(a), tb = distTriangles(b);
  if (ta.empty() && tb.empty()) return 0.0;
  if (ta.empty() || tb.empty()) return std::numeric_limits<double>::infinity();
  DistTree treeA(ta.begin(), ta.end()), treeB(tb.begin(), tb.end());
  // Build both trees up front: lazy construction inside concurrent queries
  // would serialize on CGAL's lock.
  tbb::parallel_invoke([&] { treeA.build(); }, [&] { treeB.build(); });
  double ab = 0.0, ba = 0.0;
  tbb::parallel_invoke([&] { ab = oneSidedHausdorff(a, treeB, samples, 0x5eed0001); },
                       [&] { ba = oneSidedHausdorff(b, treeA, samples, 0x5eed0002); });
  return std::max(ab, ba);
}

// ---------------------------------------------------------------- directory

namespace {

namespace fs = std::filesystem;

// The reasons collected for one global item ("files", "labels").
struct Problems {
  std::vector<std::string> list;
  void add(std::string s) { list.push_back(std::move(s)); }
  CheckItem item(const std::string& name, const std::string& okDetail) const {
    if (list.empty()) return {name, true, okDetail};
    std::string detail = std::to_string(list.size()) + " problem" + (list.size() > 1 ? "s" : "") + ": " + list[0];
    for (size_t i = 1; i < std::min<size_t>(list.size(), 4); ++i) detail += "; " + list[i];
    if (list.size() > 4) detail += "; ...";
    return failed(name, static_cast<int>(list.size()), detail);
  }
};

struct OutputParameters {
  bool shell = true;                ///< missing counts as true: check the stricter setting
  std::optional<Vec3> buildVolume;  ///< (X, Y, Z), model units
  std::optional<PrintSettings> print;  ///< --process print: parts keep Eq. 17 instead of (C1)/(C2)
};

struct PartEntry {
  int id = -1;
  int overhangFaces = 0;  ///< --process print: result.json's print.overhang_faces
  Vec3 direction = Vec3::UnitZ();
  std::string file;
  bool readable = false;
};

std::optional<nlohmann::json> readResultJson(const fs::path& dir, Problems& files) {
  const std::string path = (dir / "result.json").string();
  std::ifstream in(path);
  if (!in) return files.add(path + ": missing or unreadable"), std::nullopt;
  try {
    nlohmann::json j = nlohmann::json::parse(in);
    if (!j.is_object() || !j.contains("format") || j["format"] != "parting-result")
      return files.add(path + ": \"format\" is not \"parting-result\""), std::nullopt;
    if (!j.contains("version") || j["version"] != 1) files.add(path + ": unsupported \"version\" (expected 1)");
    if (!j.contains("parts") || !j["parts"].is_array() || j["parts"].empty())
      return files.add(path + ": \"parts\" is missing or empty"), std::nullopt;
    return j;
  } catch (const nlohmann::json::exception& e) {
    files.add(path + ": " + e.what());
  }
  return std::nullopt;
}

std::optional<Vec3> readVec3(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 3) return std::nullopt;
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) return std::nullopt;
    v[i] = j[i].get<double>();
  }
  if (!v.allFinite()) return std::nullopt;
  return v;
}

OutputParameters readParameters(const nlohmann::json& result, Problems& files) {
  OutputParameters p;
  const auto it = result.find("parameters");
  if (it == result.end() || !it->is_object()) return files.add("result.json: \"parameters\" missing"), p;
  if (!it->contains("shell") || !(*it)["shell"].is_boolean())
    files.add("result.json: \"parameters.shell\" missing or not a boolean");
  else
    p.shell = (*it)["shell"].get<bool>();
  if (it->contains("build_volume") && !(*it)["build_volume"].is_null()) {
    p.buildVolume = readVec3((*it)["build_volume"]);
    if (!p.buildVolume || p.buildVolume->minCoeff() <= 0.0)
      files.add("result.json: \"parameters.build_volume\" is not null or three positive numbers"), p.buildVolume.reset();
  }
  if (result.value("process", std::string()) == "print") {
    p.print = readPrintSettings(result.value("print", nlohmann::json()));
    if (!p.print) files.add("result.json: \"print\" has no valid overhang_angle and base_tolerance"), p.print = PrintSettings{};
  }
  return p;
}

// readTriangles does not validate; the checker must not index out of range.
std::optional<TriMesh> readMeshFile(const fs::path& path, Problems& files) {
  if (!fs::exists(path)) return files.add(path.string() + ": missing"), std::nullopt;
  try {
    TriMesh m = readTriangles(path.string());
    for (int f = 0; f < m.numFaces(); ++f)
      for (int k = 0; k < 3; ++k)
        if (m.F[f][k] < 0 || m.F[f][k] >= m.numVertices())
          return files.add(path.string() + ": face " + std::to_string(f) + " has a vertex index out of range"),
                 std::nullopt;
    for (const Vec3& p : m.V)
      if (!p.allFinite()) return files.add(path.string() + ": a coordinate is not finite"), std::nullopt;
    return m;
  } catch (const std::exception& e) {
    files.add(e.what());
  }
  return std::nullopt;
}

// One part entry of result.json and its files; `mesh` is left empty when unreadable.
PartEntry readPart(const nlohmann::json& j, size_t index, const fs::path& dir, TriMesh& mesh, Problems& files) {
  PartEntry part;
  const std::string where = "result.json: parts[" + std::to_string(index) + "]";
  if (!j.is_object()) return files.add(where + " is not an object"), part;
  if (j.contains("id") && j["id"].is_number_integer()) part.id = j["id"].get<int>();
  const std::optional<Vec3> d = j.contains("direction") ? readVec3(j["direction"]) : std::nullopt;
  if (!d || !(d->norm() > 0.0)) return files.add(where + ": \"direction\" is not a nonzero 3-vector"), part;
  if (std::abs(d->norm() - 1.0) > 1e-6) files.add(where + ": \"direction\" is not a unit vector");
  part.direction = d->normalized();
  const nlohmann::json print = j.value("print", nlohmann::json());
  if (print.is_object()) part.overhangFaces = print.value("overhang_faces", 0);
  if (!j.contains("file") || !j["file"].is_string()) return files.add(where + ": \"file\" missing"), part;
  part.file = j["file"].get<std::string>();
  std::optional<TriMesh> m = readMeshFile(dir / part.file, files);
  if (!m) return part;
  if (j.contains("stl")) {
    const std::optional<TriMesh> stl =
        j["stl"].is_string() ? readMeshFile(dir / j["stl"].get<std::string>(), files) : std::nullopt;
    if (!j["stl"].is_string()) files.add(where + ": \"stl\" is not a string");
    if (stl && stl->numFaces() != m->numFaces())
      files.add(j["stl"].get<std::string>() + ": " + std::to_string(stl->numFaces()) + " faces, " + part.file +
                " has " + std::to_string(m->numFaces()));
  }
  mesh = std::move(*m);
  part.readable = true;
  return part;
}

void checkPartIds(const std::vector<PartEntry>& parts, Problems& files) {
  std::vector<int> ids;
  for (const PartEntry& p : parts) ids.push_back(p.id);
  std::sort(ids.begin(), ids.end());
  for (int i = 0; i < static_cast<int>(ids.size()); ++i)
    if (ids[i] != i) return files.add("result.json: part ids are not 0.." + std::to_string(ids.size() - 1));
}

using FaceKey = std::array<double, 9>;

// A face by its coordinates, rotated to start at its smallest vertex: the
// same triangle with the same winding gives the same key in any file.
FaceKey faceKey(const TriMesh& m, int f) {
  std::array<CoordKey, 3> c;
  for (int k = 0; k < 3; ++k) c[k] = coordKey(m.V[m.F[f][k]]);
  const int first = static_cast<int>(std::min_element(c.begin(), c.end()) - c.begin());
  FaceKey key;
  for (int k = 0; k < 3; ++k)
    for (int x = 0; x < 3; ++x) key[3 * k + x] = c[(first + k) % 3][x];
  return key;
}

// The part files together must be exactly the faces of deformed.obj (same
// coordinates and winding), each face in one part.
void checkPartition(const std::vector<TriMesh>& meshes, const TriMesh& deformed, Problems& files) {
  std::vector<FaceKey> whole, fromParts;
  for (int f = 0; f < deformed.numFaces(); ++f) whole.push_back(faceKey(deformed, f));
  for (const TriMesh& m : meshes)
    for (int f = 0; f < m.numFaces(); ++f) fromParts.push_back(faceKey(m, f));
  tbb::parallel_invoke([&] { std::sort(whole.begin(), whole.end()); },
                       [&] { std::sort(fromParts.begin(), fromParts.end()); });
  std::vector<FaceKey> extra, lacking;
  std::set_difference(fromParts.begin(), fromParts.end(), whole.begin(), whole.end(), std::back_inserter(extra));
  std::set_difference(whole.begin(), whole.end(), fromParts.begin(), fromParts.end(), std::back_inserter(lacking));
  auto at = [](const FaceKey& k) { return fmt(Vec3(k[0], k[1], k[2])); };
  if (!extra.empty())
    files.add(std::to_string(extra.size()) + " part-file faces are not faces of deformed.obj (first at " +
              at(extra[0]) + ")");
  if (!lacking.empty())
    files.add(std::to_string(lacking.size()) + " faces of deformed.obj are in no part file (first at " +
              at(lacking[0]) + ")");
}

// labels.txt: one integer in [0, parts) per input triangle; every part used.
// `triangles` or `parts` < 0 means unknown (reported elsewhere).
CheckItem checkLabels(const fs::path& path, int triangles, int parts) {
  std::ifstream in(path);
  if (!in) return failed("labels", 1, path.string() + ": missing or unreadable");
  Problems problems;
  std::vector<char> used(std::max(parts, 0), 0);
  std::string line;
  int lines = 0, bad = 0, outOfRange = 0;
  while (std::getline(in, line)) {
    ++lines;
    const char* s = line.c_str();
    char* end = nullptr;
    const long value = std::strtol(s, &end, 10);
    while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
    if (end == s || *end != '\0') {
      if (bad++ == 0) problems.add("line " + std::to_string(lines) + " is not an integer: \"" + line + "\"");
    } else if (parts >= 0 && (value < 0 || value >= parts)) {
      if (outOfRange++ == 0)
        problems.add("line " + std::to_string(lines) + ": part id " + std::to_string(value) + " not in [0, " +
                     std::to_string(parts) + ")");
    } else if (parts >= 0) {
      used[value] = 1;
    }
  }
  if (triangles >= 0 && lines != triangles)
    problems.add(std::to_string(lines) + " lines, the input has " + std::to_string(triangles) + " triangles");
  for (int p = 0; p < parts; ++p)
    if (!used[p]) {
      problems.add("part " + std::to_string(p) + " is used by no triangle");
      break;
    }
  if (bad > 1) problems.add(std::to_string(bad) + " lines are not integers");
  if (outOfRange > 1) problems.add(std::to_string(outOfRange) + " part ids out of range");
  return problems.item("labels", std::to_string(lines) + " labels, all " + std::to_string(parts) + " parts used");
}

// C1, C2, C4, connected for one part (C3 is global and inserted later).
PartCheck checkPart(const PartEntry& entry, const TriMesh& mesh, const OutputParameters& params,
                    const CheckOptions& options) {
  PartCheck pc;
  pc.id = entry.id;
  pc.faces = mesh.numFaces();
  if (!entry.readable) {
    for (const char* name : {"C1", "C2", "C3", "C4", "connected"})
      pc.items.push_back(skippedItem(name, "part file unreadable"));
    return pc;
  }
  if (params.print) {  // Sec 8.5: printed in layers, the part need only keep its overhang (Eq. 17)
    pc.items.push_back(checkPrintSurface(mesh, entry.direction, *params.print, entry.overhangFaces));
    pc.items.push_back(skippedItem("C2", "not required (print, Sec 8.5)"));
  } else {
    pc.items.push_back(checkC1(mesh, entry.direction, options.c1Tolerance));
    pc.items.push_back(checkC2(mesh, entry.direction));
  }
  pc.items.push_back(skippedItem("C3", "not required (shell: false)"));
  pc.items.push_back(params.buildVolume ? checkC4(mesh, entry.direction, *params.buildVolume, options.c4Tolerance)
                                        : skippedItem("C4", "no build volume"));
  pc.items.push_back(checkConnected(mesh));
  return pc;
}

CheckItem deviationItem(double distance, double diagonal, const CheckOptions& options, double* fraction) {
  *fraction = diagonal > 0.0 ? distance / diagonal : (distance > 0.0 ? INFINITY : 0.0);
  const std::string detail = "Hausdorff distance " + fmt(distance) + " = " + fmt(*fraction) +
                             " of the input bbox diagonal (max " + fmt(options.maxDeviation) + ")";
  return *fraction <= options.maxDeviation ? CheckItem{"deviation", true, detail} : failed("deviation", 1, detail);
}

}  // namespace

CheckReport checkOutputDirectory(const std::string& inputPath, const std::string& outDir,
                                 const CheckOptions& options, const Progress& progress) {
  progress.report("check: reading", 0.0);
  const fs::path dir(outDir);
  Problems files;
  if (!fs::is_directory(dir)) files.add(outDir + ": not a directory");
  const std::optional<nlohmann::json> result = readResultJson(dir, files);
  // Only the path is taken from result.json (when none is given); every count
  // comes from loading the input itself.
  std::optional<LoadedMesh> input;
  try {
    std::string path = inputPath;
    if (path.empty() && result && result->contains("input")) path = result->at("input").value("path", std::string());
    if (path.empty()) throw InputError("no input mesh given (and result.json names none)");
    input = loadMesh(path);
  } catch (const std::exception& e) {
    files.add(e.what());
  }
  const OutputParameters params = result ? readParameters(*result, files) : OutputParameters{};
  std::vector<PartEntry> entries;
  std::vector<TriMesh> meshes;
  if (result) {
    const auto& list = (*result)["parts"];
    meshes.resize(list.size());
    for (size_t i = 0; i < list.size(); ++i) entries.push_back(readPart(list[i], i, dir, meshes[i], files));
    checkPartIds(entries, files);
  }
  progress.checkCancel();
  const std::optional<TriMesh> deformed = readMeshFile(dir / "deformed.obj", files);
  const bool allReadable = std::all_of(entries.begin(), entries.end(), [](const PartEntry& p) { return p.readable; });
  if (deformed && result && allReadable) checkPartition(meshes, *deformed, files);

  CheckReport report;
  report.global.push_back(files.item("files", std::to_string(entries.size()) + " parts, deformed.obj and input read"));
  report.global.push_back(input && result ? checkLabels(dir / "labels.txt", input->inputTriangles,
                                                        static_cast<int>(entries.size()))
                                          : skippedItem("labels", "needs the input and result.json"));
  report.parts.resize(entries.size());
  std::vector<CheckItem> c3;
  double distance = -1.0;
  std::atomic<int> done{0};
  tbb::parallel_invoke(
      [&] {
        tbb::parallel_for(size_t(0), entries.size(), [&](size_t i) {
          progress.checkCancel();
          report.parts[i] = checkPart(entries[i], meshes[i], params, options);
          progress.report("check: parts", double(++done) / entries.size());
        });
      },
      [&] {
        if (!params.shell) return;
        std::vector<Vec3> directions;
        for (const PartEntry& p : entries) directions.push_back(p.direction);
        c3 = checkC3(meshes, directions, options.c3Tolerance);
      },
      [&] {
        if (options.hausdorff && input && deformed)
          distance = hausdorffDistance(*deformed, input->mesh, options.hausdorffSamples);
      });
  progress.checkCancel();
  for (size_t i = 0; i < c3.size(); ++i)
    if (entries[i].readable) report.parts[i].items[2] = c3[i];
  // --process mill (core/mill_check.h): each part's solid and G-code.
  if (result && result->value("process", std::string()) == "mill") {
    const nlohmann::json summary = result->value("mill", nlohmann::json::object());
    tbb::parallel_for(size_t(0), entries.size(), [&](size_t i) {
      progress.checkCancel();
      std::vector<CheckItem> items =
          entries[i].readable ? checkMillPart((*result)["parts"][i], summary.is_object() ? summary : nlohmann::json::object(),
                                              meshes[i], outDir)
                              : std::vector<CheckItem>{skippedItem("solid", "part file unreadable"),
                                                       skippedItem("gcode", "part file unreadable")};
      report.parts[i].items.insert(report.parts[i].items.end(), items.begin(), items.end());
    });
  }
  // --process print (core/print_check.h): each piece a solid, its support re-measured.
  if (result && params.print) {
    std::vector<TriMesh> printSolids(entries.size());  // as read for the part rows, for the plate row
    tbb::parallel_for(size_t(0), entries.size(), [&](size_t i) {
      progress.checkCancel();
      std::vector<CheckItem> items =
          entries[i].readable ? checkPrintPiece((*result)["parts"][i], *params.print, outDir, &printSolids[i])
                              : std::vector<CheckItem>{skippedItem("solid", "part file unreadable"),
                                                       skippedItem("support", "part file unreadable")};
      report.parts[i].items.insert(report.parts[i].items.end(), items.begin(), items.end());
    });
    report.global.push_back(checkPrintPlate(*result, outDir, printSolids));
  }
  // --process mold (core/mold_check.h): each piece a solid; the removal verdict re-derived from the files.
  if (result && result->value("process", std::string()) == "mold") {
    for (size_t i = 0; i < entries.size(); ++i)
      report.parts[i].items.push_back(entries[i].readable ? checkMoldPiece((*result)["parts"][i], outDir)
                                                          : skippedItem("solid", "part file unreadable"));
    std::vector<Vec3> directions;
    for (const PartEntry& p : entries) directions.push_back(p.direction);
    std::vector<TriMesh> pieces;
    const std::string unread = readMoldPieces(*result, outDir, &pieces);
    if (!unread.empty() || pieces.size() != entries.size()) {
      const std::string why = unread.empty() ? "result.json: pieces and parts differ in number" : unread;
      for (const char* item : {"removal", "keys", "vents"}) report.global.push_back({item, false, why, 1});
    } else {
      report.global.push_back(allReadable ? checkMoldRemoval(*result, meshes, pieces, directions, progress)
                                          : skippedItem("removal", "needs every part file"));
      report.global.push_back(checkMoldKeys(*result, pieces));
      report.global.push_back(checkMoldVents(*result, pieces));
    }
  }
  if (distance >= 0.0)
    report.global.push_back(deviationItem(distance, boundingBoxDiagonal(input->mesh), options, &report.hausdorff));
  else
    report.global.push_back(skippedItem("deviation", options.hausdorff ? "needs the input and deformed.obj"
                                                                       : "not computed (disabled)"));
  report.ok = report.problems() == 0;
  progress.report("check", 1.0);
  return report;
}

// ---------------------------------------------------------------- report output

int CheckReport::problems() const {
  int n = 0;
  for (const CheckItem& item : global) n += !item.ok;
  for (const PartCheck& part : parts)
    for (const CheckItem& item : part.items) n += !item.ok;
  return n;
}

namespace {

nlohmann::json itemJson(const CheckItem& item) {
  return {{"name", item.name}, {"ok", item.ok}, {"skipped", item.skipped}, {"violations", item.violations},
          {"detail", item.detail}};
}

const char* cell(const CheckItem& item) { return item.skipped ? "-" : item.ok ? "ok" : "FAIL"; }

}  // namespace

nlohmann::json CheckReport::toJson() const {
  nlohmann::json j = {{"format", "parting-check"}, {"version", 1}, {"ok", ok}, {"problems", problems()}};
  j["hausdorff"] = hausdorff >= 0.0 && std::isfinite(hausdorff) ? nlohmann::json(hausdorff) : nlohmann::json();
  j["global"] = nlohmann::json::array();
  for (const CheckItem& item : global) j["global"].push_back(itemJson(item));
  j["parts"] = nlohmann::json::array();
  for (const PartCheck& part : parts) {
    nlohmann::json p = {{"id", part.id}, {"faces", part.faces}, {"items", nlohmann::json::array()}};
    for (const CheckItem& item : part.items) p["items"].push_back(itemJson(item));
    j["parts"].push_back(p);
  }
  return j;
}

std::string CheckReport::toTable() const {
  std::ostringstream out;
  char row[160];
  std::snprintf(row, sizeof row, "%-6s %10s  %-5s %-5s %-5s %-5s %-9s", "part", "faces", "C1", "C2", "C3", "C4",
                "connected");
  out << row;
  // Process checks (mill: solid, gcode) follow the five of every output.
  for (size_t k = 5; !parts.empty() && k < parts[0].items.size(); ++k) {
    std::snprintf(row, sizeof row, " %-5s", parts[0].items[k].name.c_str());
    out << row;
  }
  out << '\n';
  std::vector<std::string> failures;
  for (const PartCheck& part : parts) {
    std::snprintf(row, sizeof row, "%-6d %10d ", part.id, part.faces);
    out << row;
    for (const CheckItem& item : part.items) {
      std::snprintf(row, sizeof row, " %-5s", cell(item));
      out << row;
      if (!item.ok) failures.push_back("part " + std::to_string(part.id) + " " + item.name + ": " + item.detail);
    }
    out << '\n';
  }
  for (const CheckItem& item : global) {
    std::snprintf(row, sizeof row, "%-10s %-5s ", item.name.c_str(), cell(item));
    out << row << item.detail << '\n';
    if (!item.ok) failures.push_back(item.name + ": " + item.detail);
  }
  for (const std::string& f : failures) out << "  " << f << '\n';
  if (problems() == 0)
    out << "OK\n";
  else
    out << "FAILED: " << problems() << " problem" << (problems() > 1 ? "s" : "") << '\n';
  return out.str();
}

}  // namespace parting
