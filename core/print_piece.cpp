#include "core/print_piece.h"

#include "core/cgal_mesh.h"
#include "core/drop_cutter.h"
#include "core/height_field_solid.h"
#include "core/mesh_io.h"
#include "core/polygon_triangulation.h"
#include "core/solid_query.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include <Eigen/SparseCholesky>

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>

namespace parting {

namespace {

uint64_t edgeKey(int a, int b) {
  return uint64_t(static_cast<uint32_t>(std::min(a, b))) << 32 | static_cast<uint32_t>(std::max(a, b));
}

// The part without its "ears": faces with two or three edges on the
// boundary. An ear's cap triangle would be the ear itself reversed (two
// faces on one spot, four on its inner edge: not manifold), so the ear and
// its cap enclose next to nothing and both are left out; the loop then runs
// along the ear's third edge. Repeated, as removing an ear can expose
// another. Unused vertices are dropped. Returns how many faces went.
int removeEars(TriMesh& part) {
  int removed = 0;
  for (bool changed = true; changed && part.numFaces() > 1;) {
    changed = false;
    std::unordered_map<uint64_t, int> uses;
    uses.reserve(part.F.size() * 3);
    for (const Face& t : part.F)
      for (int k = 0; k < 3; ++k) ++uses[edgeKey(t[k], t[(k + 1) % 3])];
    std::vector<Face> kept;
    kept.reserve(part.F.size());
    for (const Face& t : part.F) {
      int boundary = 0;
      for (int k = 0; k < 3; ++k) boundary += uses[edgeKey(t[k], t[(k + 1) % 3])] == 1;
      if (boundary >= 2 && kept.size() + 1 < part.F.size()) {
        changed = true;
        ++removed;
        continue;
      }
      kept.push_back(t);
    }
    part.F = std::move(kept);
  }
  if (removed == 0) return 0;
  std::vector<int> index(part.V.size(), -1);
  TriMesh compact;
  for (Face& t : part.F)
    for (int& v : t) {
      if (index[v] < 0) index[v] = compact.numVertices(), compact.V.push_back(part.V[v]);
      v = index[v];
    }
  part.V = std::move(compact.V);
  return removed;
}

// One boundary loop closed by a surface, the loop's vertices reused.
struct Cap {
  std::vector<Face> faces;      // index the part's vertices, plus `extra` appended after them
  std::vector<Vec3> extra;      // interior points, or a fan's centre
  bool fan = false;             // closed by a fan: the loop's projection could not be triangulated
  Vec3 normal = Vec3::Zero();   // unit outward normal of the loop's best plane (zero if degenerate)
  double area = 0.0;
  double flatness = 0.0;        // largest distance of a loop vertex from that plane
};

// The cap of one loop. Boundary edges run a->b in their face's winding, so the
// cap runs each b->a: its outward side is opposite the loop's Newell normal.
// Triangulated in the loop's best plane on the loop's own vertices
// (Sec 8.5: "triangulate the base planes"); a fan around the centroid when the
// loop does not project to a simple polygon there.
// `partEdges` holds the part's edges (edgeKey): a cap chord that is also an
// edge inside the part would give that edge four faces, so such a
// triangulation is refused for the fan too.
// Points on a square grid strictly inside the polygon `loop` (2D, closed),
// clear of its edges by half the spacing: the spacing twice the mean edge
// length, coarser if that would give more than kMaxPoints.
std::vector<Vec2> interiorGrid(const std::vector<Vec2>& loop) {
  constexpr size_t kMaxPoints = 4000;
  const size_t n = loop.size();
  double perimeter = 0.0, area = 0.0;
  Vec2 lo = loop[0], hi = loop[0];
  for (size_t i = 0; i < n; ++i) {
    const Vec2 &a = loop[i], &b = loop[(i + 1) % n];
    perimeter += (b - a).norm();
    area += 0.5 * (a.x() * b.y() - a.y() * b.x());
    lo = lo.cwiseMin(a), hi = hi.cwiseMax(a);
  }
  double spacing = 2.0 * perimeter / n;
  spacing = std::max(spacing, std::sqrt(std::abs(area) / kMaxPoints));
  if (!(spacing > 0.0)) return {};
  const auto clear = [&](const Vec2& p) {
    bool inside = false;
    for (size_t i = 0; i < n; ++i) {
      const Vec2 &a = loop[i], &b = loop[(i + 1) % n];
      if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y()))
        inside = !inside;
      const Vec2 ab = b - a;
      const double t = ab.squaredNorm() > 0.0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      if ((a + t * ab - p).norm() < 0.5 * spacing) return false;
    }
    return inside;
  };
  std::vector<Vec2> out;
  for (double y = lo.y() + 0.5 * spacing; y < hi.y(); y += spacing)
    for (double x = lo.x() + 0.5 * spacing; x < hi.x(); x += spacing)
      if (clear({x, y})) out.emplace_back(x, y);
  return out;
}

// Heights of a triangulation's interior vertices (indices n.. n+m-1, after
// the n loop vertices whose heights are given) that make each the mean of its
// neighbours: the discrete harmonic extension of the loop's heights.
std::vector<double> harmonicHeights(const std::vector<Face>& faces, const std::vector<double>& loopHeight,
                                    size_t interiorCount) {
  const int n = static_cast<int>(loopHeight.size()), m = static_cast<int>(interiorCount);
  if (m == 0) return {};
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m);
  std::unordered_set<uint64_t> seen;
  for (const Face& t : faces)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (!seen.insert(edgeKey(a, b)).second) continue;
      for (const auto& [i, j] : {std::pair{a, b}, std::pair{b, a}}) {
        if (i < n) continue;  // a loop vertex: fixed
        entries.emplace_back(i - n, i - n, 1.0);
        if (j < n) rhs[i - n] += loopHeight[j];
        else entries.emplace_back(i - n, j - n, -1.0);
      }
    }
  Eigen::SparseMatrix<double> L(m, m);
  L.setFromTriplets(entries.begin(), entries.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
  const Eigen::VectorXd h = solver.solve(rhs);
  if (solver.info() != Eigen::Success) return std::vector<double>(m, 0.0);
  return {h.data(), h.data() + m};
}

// How a loop is closed: triangulated in its own best plane, triangulated in
// the plane normal to the part's direction (closer to the surface where the
// seam follows a layer), all loops at once by an inward copy of the part
// (inwardCopy), or fanned around its centre. (Leaving out the faces
// along a seam that lie beyond its cap was tried: on bimba it ate half of
// small pieces and fixed none of the large ones.)
enum class CapStyle { kLoopPlane, kDirectionPlane, kOffset, kFan };

// Centre and outward unit normal (opposite the Newell normal, see closeLoop) of a loop's best plane.
std::pair<Vec3, Vec3> loopPlane(const TriMesh& part, const std::vector<int>& loop) {
  Vec3 centre = Vec3::Zero(), newell = Vec3::Zero();
  for (const int v : loop) centre += part.V[v];
  centre /= static_cast<double>(loop.size());
  for (size_t i = 0; i < loop.size(); ++i)
    newell += (part.V[loop[i]] - centre).cross(part.V[loop[(i + 1) % loop.size()]] - centre);
  return {centre, newell.norm() > 0.0 ? Vec3(-newell.normalized()) : Vec3::Zero()};
}


Cap closeLoop(const TriMesh& part, const std::vector<int>& loop, int firstExtraIndex,
              const std::unordered_set<uint64_t>& partEdges, CapStyle style, const Vec3& direction) {
  Cap cap;
  const size_t n = loop.size();
  Vec3 centre;
  std::tie(centre, cap.normal) = loopPlane(part, loop);
  for (const int v : loop) cap.flatness = std::max(cap.flatness, std::abs((part.V[v] - centre).dot(cap.normal)));

  bool triangulated = false;
  // The plane the loop is triangulated in, facing the cap's way.
  const Vec3 plane = style == CapStyle::kDirectionPlane && direction.dot(cap.normal) != 0.0
                         ? Vec3(direction.dot(cap.normal) > 0.0 ? direction : -direction)
                         : cap.normal;
  if (style != CapStyle::kFan && plane.norm() > 0.0 && n >= 3) {
    const Vec3 u = plane.unitOrthogonal(), w = plane.cross(u);  // u x w = normal: CCW faces face outward
    std::vector<Vec2> points(n);
    std::vector<double> height(n);
    for (size_t i = 0; i < n; ++i) {
      const Vec3 q = part.V[loop[i]] - centre;
      points[i] = {u.dot(q), w.dot(q)};
      height[i] = plane.dot(q);
    }
    std::vector<int> cycle(n);
    std::iota(cycle.begin(), cycle.end(), 0);
    const std::vector<Vec2> inner = interiorGrid(points);
    std::vector<int> interior(inner.size());
    std::iota(interior.begin(), interior.end(), static_cast<int>(n));
    points.insert(points.end(), inner.begin(), inner.end());
    try {
      const std::vector<Face> faces = triangulateCycles({cycle}, points, n, interior);
      // A chord joins loop positions i, j (not interior points) that are not neighbours along the loop.
      const auto chordInPart = [&](int i, int j) {
        const int gap = std::abs(i - j), size = static_cast<int>(n);
        return i < size && j < size && gap != 1 && gap != size - 1 && partEdges.count(edgeKey(loop[i], loop[j]));
      };
      bool clash = false;
      for (const Face& t : faces)
        for (int k = 0; k < 3; ++k) clash = clash || chordInPart(t[k], t[(k + 1) % 3]);
      if (faces.size() == n - 2 + 2 * inner.size() && !clash) {
        // Interior points follow the loop's heights, harmonically over the
        // triangulation: a non-flat seam gets a smooth cap that bends with it
        // (a graph over the plane, so it cannot cross itself) instead of long
        // flat triangles that cut the surface next to the loop.
        const std::vector<double> lifted = harmonicHeights(faces, height, inner.size());
        for (size_t k = 0; k < inner.size(); ++k)
          cap.extra.push_back(centre + inner[k].x() * u + inner[k].y() * w + lifted[k] * plane);
        const auto vertex = [&](int i) { return i < static_cast<int>(n) ? loop[i] : firstExtraIndex + i - static_cast<int>(n); };
        for (const Face& t : faces) cap.faces.push_back({vertex(t[0]), vertex(t[1]), vertex(t[2])});
        triangulated = true;
      }
    } catch (const std::exception&) {
      // the loop crosses itself in its plane: fan below
    }
  }
  if (!triangulated) {
    cap.fan = true;
    cap.extra.assign(1, centre);
    for (size_t i = 0; i < n; ++i) cap.faces.push_back({firstExtraIndex, loop[(i + 1) % n], loop[i]});
  }
  const auto point = [&](int v) { return v < firstExtraIndex ? part.V[v] : cap.extra[v - firstExtraIndex]; };
  for (const Face& t : cap.faces)
    cap.area += 0.5 * (point(t[1]) - point(t[0])).cross(point(t[2]) - point(t[0])).norm();
  return cap;
}

double meshArea(const TriMesh& m) {
  double a = 0.0;
  for (int f = 0; f < m.numFaces(); ++f) a += faceArea(m, f);
  return a;
}

// `part` with each chord (an inner edge whose two ends lie on the boundary)
// split at its midpoint, the faces beside it fanned from that point.
TriMesh chordsSplit(const TriMesh& part, const std::vector<char>& onBoundary) {
  std::unordered_map<uint64_t, int> uses;
  uses.reserve(part.F.size() * 3);
  for (const Face& t : part.F)
    for (int k = 0; k < 3; ++k) ++uses[edgeKey(t[k], t[(k + 1) % 3])];
  TriMesh out;
  out.V = part.V;
  std::unordered_map<uint64_t, int> midpoint;
  for (const Face& t : part.F)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const uint64_t key = edgeKey(a, b);
      if (uses[key] == 2 && onBoundary[a] && onBoundary[b] && !midpoint.count(key)) {
        midpoint[key] = out.numVertices();
        out.V.push_back(0.5 * (part.V[a] + part.V[b]));
      }
    }
  for (const Face& t : part.F) {
    std::vector<int> polygon;  // the face's corners with its chords' midpoints between them
    int start = -1;
    for (int k = 0; k < 3; ++k) {
      polygon.push_back(t[k]);
      const auto it = midpoint.find(edgeKey(t[k], t[(k + 1) % 3]));
      if (it == midpoint.end()) continue;
      start = static_cast<int>(polygon.size());
      polygon.push_back(it->second);
    }
    if (start < 0) {
      out.F.push_back(t);
      continue;
    }
    const int n = static_cast<int>(polygon.size());
    if (n == 6) {  // all three edges split: the midpoint triangle and three corners
      out.F.push_back({polygon[0], polygon[1], polygon[5]});
      out.F.push_back({polygon[2], polygon[3], polygon[1]});
      out.F.push_back({polygon[4], polygon[5], polygon[3]});
      out.F.push_back({polygon[1], polygon[3], polygon[5]});
      continue;
    }
    // A fan from a midpoint: no triangle has it and its own edge's two ends.
    for (int i = 1; i + 1 < n; ++i)
      out.F.push_back({polygon[start], polygon[(start + i) % n], polygon[(start + i + 1) % n]});
  }
  return out;
}

// Per vertex of `part`, the shortest path along its edges to a boundary
// vertex (Dijkstra from all of them at once).
std::vector<double> distanceToBoundary(const TriMesh& part, const std::vector<char>& onBoundary,
                                       const std::vector<std::vector<int>>& neighbours) {
  std::vector<double> dist(part.V.size(), std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  for (size_t v = 0; v < part.V.size(); ++v)
    if (onBoundary[v]) dist[v] = 0.0, queue.emplace(0.0, static_cast<int>(v));
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (const int w : neighbours[v]) {
      const double through = d + (part.V[w] - part.V[v]).norm();
      if (through < dist[w]) dist[w] = through, queue.emplace(through, w);
    }
  }
  return dist;
}

// Sec 8.5 assumes flat seams; a thin, curved sheet or a tube split along its
// length has none, and every planar cap cuts through it. Its cap is then a
// copy of the part moved inward (inwardCopy) by a fraction of the solid's
// thickness under each vertex (a ray along the inward normal into `whole`),
// sharing the part's boundary: a thinner piece, which still prints but does
// not meet its neighbour on a common face. What does not depend on the
// fraction is prepared once per part.
struct InwardCopyPlan {
  TriMesh part;                              // the shaved part, its chords split
  std::vector<char> onBoundary;              // per vertex of `part`
  std::vector<std::vector<int>> neighbours;  // per vertex: the next corner of each of its faces
  std::vector<Vec3> direction;               // per vertex: unit, inward is -direction
  std::vector<double> thickness;             // per vertex: the solid's, along -direction (inf when a ray escapes)
  std::vector<double> limit;                 // per vertex: the deepest the copy may go (rim and curvature)
};

// The plan for `shaved` (its ears removed); nullopt when a normal is undefined.
std::optional<InwardCopyPlan> planInwardCopy(const TriMesh& shaved, const SolidQuery& whole) {
  InwardCopyPlan plan;
  std::vector<char> onBoundary(shaved.V.size(), 0);
  for (const auto& edge : boundaryEdges(shaved)) onBoundary[edge[0]] = onBoundary[edge[1]] = 1;
  plan.part = chordsSplit(shaved, onBoundary);
  const TriMesh& part = plan.part;
  onBoundary.resize(part.V.size(), 0);
  const size_t n = part.V.size();
  std::vector<Vec3> normal(n, Vec3::Zero());
  std::vector<std::vector<int>> neighbours(n);
  std::vector<std::vector<Vec3>> faceUnits(n);  // per vertex: its faces' unit normals
  for (int f = 0; f < part.numFaces(); ++f) {
    const Face& t = part.F[f];
    const Vec3 area = faceAreaVector(part, f);
    for (int k = 0; k < 3; ++k) {
      normal[t[k]] += area;
      neighbours[t[k]].push_back(t[(k + 1) % 3]);
      faceUnits[t[k]].push_back(area.normalized());
    }
  }
  for (Vec3& nv : normal) {
    if (!(nv.norm() > 0.0)) return std::nullopt;
    nv.normalize();
  }
  // Scan noise tilts single normals; the copy moves along smoothed ones, or
  // neighbouring vertices moving apart at an angle would cross.
  for (int round = 0; round < 4; ++round) {
    std::vector<Vec3> next = normal;
    for (size_t v = 0; v < n; ++v) {
      for (const int w : neighbours[v]) next[v] += normal[w];
      if (next[v].norm() > 0.0) next[v].normalize();
    }
    normal = std::move(next);
  }
  // Smoothing may tilt a direction out from under one of the vertex's own
  // faces (at a crease); the copy would then poke through that face at any
  // depth. Such a vertex takes the direction that lies deepest under all of
  // its faces (searched among their normals' bisectors, then nudged).
  const auto clearance = [&](size_t v, const Vec3& d) {  // how far under its lowest face d points
    double lowest = 1.0;
    for (const Vec3& f : faceUnits[v]) lowest = std::min(lowest, f.dot(d));
    return lowest;
  };
  for (size_t v = 0; v < n; ++v) {
    if (faceUnits[v].empty() || clearance(v, normal[v]) >= 0.2) continue;
    // The best of the smoothed normal, the faces' normals and their pairs'
    // bisectors, then nudged towards the lowest face with shrinking steps.
    Vec3 best = normal[v];
    const std::vector<Vec3>& fs = faceUnits[v];
    for (size_t i = 0; i < fs.size(); ++i)
      for (size_t j = i; j < fs.size(); ++j) {
        const Vec3 d = fs[i] + fs[j];
        if (d.norm() > 0.0 && clearance(v, d.normalized()) > clearance(v, best)) best = d.normalized();
      }
    for (double step = 0.5; step > 0.01 && clearance(v, best) < 0.2; step *= 0.7) {
      const Vec3* worst = &fs[0];
      for (const Vec3& f : fs)
        if (f.dot(best) < worst->dot(best)) worst = &f;
      const Vec3 nudged = (best + step * *worst).normalized();
      if (clearance(v, nudged) > clearance(v, best)) best = nudged;
    }
    normal[v] = best;
  }
  // The copy leaves the rim no steeper than 1 in 2 (depth <= half the
  // distance along the part's edges to the boundary) and stays above the
  // centres of curvature (depth <= half the radius where the part is convex):
  // deeper, it would fold over itself.
  const std::vector<double> rim = distanceToBoundary(part, onBoundary, neighbours);
  const auto box = whole.box();
  const double lift = 1e-6 * (box[1] - box[0]).norm();
  plan.thickness.assign(n, 0.0);
  plan.limit.assign(n, 0.0);
  for (size_t v = 0; v < n; ++v) {
    if (onBoundary[v]) continue;
    plan.thickness[v] = whole.rayDistance(part.V[v] - lift * normal[v], -normal[v]);
    double curvature = 0.0;  // of the part's convex bending at v
    for (const int w : neighbours[v]) {
      const Vec3 step = part.V[w] - part.V[v];
      const double turn = (normal[v] - normal[w]).dot(-step);  // > 0 where the normals spread outward
      if (step.squaredNorm() > 0.0 && turn > 0.0) curvature = std::max(curvature, turn / step.squaredNorm());
    }
    plan.limit[v] = std::min(0.5 * rim[v], curvature > 0.0 ? 0.5 / curvature : rim[v]);
  }
  plan.onBoundary = std::move(onBoundary);
  plan.neighbours = std::move(neighbours);
  plan.direction = std::move(normal);
  return plan;
}

// The part closed by its copy moved inward by `fraction` of the thickness
// (within the plan's limits). `fraction` stays below a half: a tube's
// half-thickness is its radius, where the copy would collapse onto the axis.
TriMesh inwardCopy(const InwardCopyPlan& plan, double fraction) {
  const TriMesh& part = plan.part;
  const std::vector<char>& onBoundary = plan.onBoundary;
  const std::vector<std::vector<int>>& neighbours = plan.neighbours;
  const size_t n = part.V.size();
  // A ray that escapes (a self-intersecting or leaky input) leaves the plan's limits.
  std::vector<double> half(n, 0.0);
  for (size_t v = 0; v < n; ++v)
    if (!onBoundary[v]) half[v] = std::min(fraction * plan.thickness[v], plan.limit[v]);
  std::vector<double> offset = half;
  // A few smoothing rounds, never deeper than at the start: a
  // vertex whose ray grazes a fold would otherwise pull its cap to a spike.
  for (int round = 0; round < 5; ++round) {
    std::vector<double> next = offset;
    for (size_t v = 0; v < n; ++v) {
      if (onBoundary[v] || neighbours[v].empty()) continue;
      double mean = 0.0;
      for (const int w : neighbours[v]) mean += offset[w];
      next[v] = std::min(half[v], 0.5 * (offset[v] + mean / neighbours[v].size()));
    }
    offset = std::move(next);
  }
  // The copy, and where it crosses itself or the part (CGAL, exact
  // predicates), those cap vertices and their neighbours lifted halfway back
  // to the part, until nothing crosses. A crossing of the part with itself
  // (a self-intersecting input) no offset can mend.
  const int partFaces = part.numFaces();
  TriMesh solid = part;
  std::vector<int> copy(n);
  for (size_t v = 0; v < n; ++v) {
    copy[v] = static_cast<int>(onBoundary[v] ? v : solid.V.size());
    if (!onBoundary[v]) solid.V.push_back(part.V[v]);
  }
  for (const Face& t : part.F) solid.F.push_back({copy[t[0]], copy[t[2]], copy[t[1]]});
  using Inexact = CGAL::Surface_mesh<CGAL::Exact_predicates_inexact_constructions_kernel::Point_3>;
  size_t before = std::numeric_limits<size_t>::max();
  for (int round = 0, stalled = 0; round < 12 && stalled < 3; ++round) {
    for (size_t v = 0; v < n; ++v)
      if (!onBoundary[v]) solid.V[copy[v]] = part.V[v] - offset[v] * plan.direction[v];
    const Inexact mesh = toSurfaceMesh<Inexact>(solid);
    std::vector<std::pair<Inexact::Face_index, Inexact::Face_index>> crossings;
    CGAL::Polygon_mesh_processing::self_intersections(mesh, std::back_inserter(crossings));
    if (crossings.empty()) break;
    stalled = crossings.size() < before ? 0 : stalled + 1;  // crossings at a crease of the input itself stay
    before = crossings.size();
    std::vector<char> lift(n, 0);
    for (const auto& pair : crossings) {
      const int f = static_cast<int>(pair.first), g = static_cast<int>(pair.second);
      if (f < partFaces && g < partFaces) return solid;  // the part itself: the solid check will say so
      for (const int c : {f, g})
        if (c >= partFaces)
          for (const int v : part.F[c - partFaces]) {
            lift[v] = 1;
            for (const int w : neighbours[v]) lift[w] = 1;
          }
    }
    for (size_t v = 0; v < n; ++v)
      if (lift[v]) offset[v] *= 0.5;
  }
  return solid;
}

// Better orientation: less support area, then fewer islands, then more on the plate.
bool lessSupport(const SupportReport& a, const SupportReport& b) {
  const double scale = 1e-9 * std::max({a.supportArea, b.supportArea, a.baseArea, b.baseArea, 1e-300});
  if (std::abs(a.supportArea - b.supportArea) > scale) return a.supportArea < b.supportArea;
  if (a.islands != b.islands) return a.islands < b.islands;
  return a.baseArea > b.baseArea + scale;
}

// The inward copy's plan of one part, made on first use by closedPart
// (which has the shaved part) and shared by the depths closedPiece tries.
struct InwardCopyCache {
  const SolidQuery* whole = nullptr;  // null: no inward copy on offer
  bool planned = false;
  std::optional<InwardCopyPlan> plan;  // nullopt once planned: a normal is undefined
};

// The part closed by a cap on each boundary loop (kOffset: by one copy
// moved inward by `offsetFraction` of the thickness, planned in `inward`);
// fills the cap fields of `piece`.
TriMesh closedPart(const TriMesh& part, CapStyle style, InwardCopyCache& inward, double offsetFraction,
                   PrintPiece& piece, std::vector<Vec3>& capNormals) {
  TriMesh solid = part;
  piece.earsRemoved = removeEars(solid);
  const TriMesh shaved = solid;
  std::unordered_set<uint64_t> partEdges;
  for (const Face& t : shaved.F)
    for (int k = 0; k < 3; ++k) partEdges.insert(edgeKey(t[k], t[(k + 1) % 3]));
  piece.caps = 0;
  piece.capArea = piece.capFlatness = 0.0;
  piece.problem.clear();
  capNormals.clear();
  const std::vector<std::vector<int>> loops = boundaryLoops(shaved);
  if (loops.empty() && !boundaryEdges(shaved).empty())
    piece.problem = "two boundary loops touch at a vertex: the part cannot be closed";
  if (style == CapStyle::kOffset) {
    for (const std::vector<int>& loop : loops) {
      const auto [centre, normal] = loopPlane(shaved, loop);
      for (const int v : loop) piece.capFlatness = std::max(piece.capFlatness, std::abs((shaved.V[v] - centre).dot(normal)));
      if (normal.norm() > 0.0) capNormals.push_back(normal);
    }
    piece.caps = static_cast<int>(loops.size());
    if (loops.empty() || !inward.whole) return {};
    if (!inward.planned) inward.plan = planInwardCopy(shaved, *inward.whole), inward.planned = true;
    if (!inward.plan) return {};
    solid = inwardCopy(*inward.plan, offsetFraction);
    piece.capArea = meshArea(solid) - meshArea(shaved);
    return solid;
  }
  for (const std::vector<int>& loop : loops) {
    const Cap cap = closeLoop(shaved, loop, solid.numVertices(), partEdges, style, piece.direction);
    solid.V.insert(solid.V.end(), cap.extra.begin(), cap.extra.end());
    solid.F.insert(solid.F.end(), cap.faces.begin(), cap.faces.end());
    ++piece.caps;
    piece.capArea += cap.area;
    piece.capFlatness = std::max(piece.capFlatness, cap.flatness);
    if (style != CapStyle::kFan && cap.fan && piece.problem.empty())
      piece.problem = "a boundary loop of " + std::to_string(loop.size()) +
                      " vertices has no flat triangulation of its own; closed by a fan around its centre";
    if (cap.normal.norm() > 0.0) capNormals.push_back(cap.normal);
  }
  return solid;
}

// The piece with the given caps: oriented, placed, rounded and checked.
void placePiece(const TriMesh& solid, const std::vector<Vec3>& capNormals, const PrintSettings& settings,
                PrintPiece& piece) {
  // The build direction: the label's, standing on a cap (a flat seam between
  // two labels is normal to neither exactly), or on a flat region of the
  // part, whichever needs least support and then rests on the most area.
  Vec3 up = piece.direction;
  piece.standsOn = "direction";
  SupportReport best = printSupport(solid, up, settings);
  const auto consider = [&](const Vec3& candidate, const char* stance) {
    const SupportReport s = printSupport(solid, candidate, settings);
    if (lessSupport(s, best)) best = s, up = candidate, piece.standsOn = stance;
  };
  for (const Vec3& n : capNormals) consider(-n, "cap");
  for (const Vec3& d : standingDirections(faceNormals(solid), faceAreas(solid), 0.01, 8)) consider(d, "flat region");
  piece.frame = fabricationFrame(solid, up);
  piece.solid = roundedToFloat(toFrame(solid, piece.frame));
  piece.solidCheck = checkSolid(piece.solid);
  piece.support = printSupport(piece.solid, Vec3::UnitZ(), settings);
}

using ExactKernel = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactMesh = CGAL::Surface_mesh<ExactKernel::Point_3>;

// The part closed and placed with the first cap style that gives a valid
// solid; `whole` (may be null) offers the offset cap.
PrintPiece closedPiece(const TriMesh& part, const Vec3& direction, const PrintSettings& settings,
                       const SolidQuery* whole) {
  // A cap triangulated in its loop's plane can cut through the part where the
  // seam is far from flat; then the other styles, the first valid solid wins.
  PrintPiece first;
  // The offset cap is tried at decreasing depths, on one plan.
  InwardCopyCache inward;
  inward.whole = whole;
  constexpr std::pair<CapStyle, double> kAttempts[] = {{CapStyle::kLoopPlane, 0.0},  {CapStyle::kDirectionPlane, 0.0},
                                                       {CapStyle::kOffset, 0.4},     {CapStyle::kOffset, 0.25},
                                                       {CapStyle::kOffset, 0.1},     {CapStyle::kFan, 0.0}};
  // A planar style whose loop had to be fanned (closedPart notes it in
  // `problem`) is valid but may enclose far more than the part: it is kept
  // only in case the offset cap fails too.
  std::optional<PrintPiece> fanned;
  for (const auto& [style, fraction] : kAttempts) {
    if (style == CapStyle::kOffset && !whole) continue;
    if (style == CapStyle::kFan && fanned) break;
    PrintPiece piece;
    piece.direction = direction.normalized();
    std::vector<Vec3> capNormals;
    const TriMesh solid = closedPart(part, style, inward, fraction, piece, capNormals);
    if (solid.F.empty()) continue;  // no offset cap (no `whole`, or an undefined normal)
    placePiece(solid, capNormals, settings, piece);
    const bool planar = style == CapStyle::kLoopPlane || style == CapStyle::kDirectionPlane;
    if (style == CapStyle::kLoopPlane && !piece.solidCheck.ok()) first = piece;
    if (piece.caps == 0) return piece;
    if (!piece.solidCheck.ok()) continue;
    if (planar && !piece.problem.empty() && whole) {
      if (!fanned) fanned = std::move(piece);
      continue;
    }
    if (style == CapStyle::kLoopPlane) return piece;
    if (!piece.problem.empty()) return piece;  // fanned, and nothing better on offer
    piece.problem = style == CapStyle::kFan ? "the flat caps cut through the part; closed by fans around the loops' centres"
                    : style == CapStyle::kOffset
                        ? "the flat caps cut through the part; closed by a copy of it moved inward by " +
                              std::to_string(static_cast<int>(std::lround(100 * fraction))) +
                              "% of the model's thickness (a thinner piece that does not meet its neighbours on a face)"
                        : "the caps in the loops' planes cut through the part; triangulated normal to its direction instead";
    return piece;
  }
  if (fanned) return std::move(*fanned);
  // Every style fails the solid check: report the loop-plane caps'.
  if (whole) first.problem += std::string(first.problem.empty() ? "" : "; ") + "an inward copy of the part still crosses itself";
  return first;
}

// The vertex-connected component of each face of `m` (the clip result
// shares vertices along its cuts); *count receives the number of components.
std::vector<int> faceComponents(const TriMesh& m, int* count) {
  std::vector<int> parent(m.V.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const Face& t : m.F) parent[find(t[1])] = find(t[0]), parent[find(t[2])] = find(t[0]);
  std::vector<int> id(m.V.size(), -1), component(m.F.size());
  *count = 0;
  for (size_t f = 0; f < m.F.size(); ++f) {
    const int root = find(m.F[f][0]);
    if (id[root] < 0) id[root] = (*count)++;
    component[f] = id[root];
  }
  return component;
}

// The component of `clipped` nearest to `inside`, as its own mesh.
TriMesh componentNear(const TriMesh& clipped, const Vec3& inside) {
  int count = 0;
  const std::vector<int> component = faceComponents(clipped, &count);
  if (count == 0) return {};
  std::vector<double> nearest(count, std::numeric_limits<double>::infinity());
  for (int f = 0; f < clipped.numFaces(); ++f) {
    const Face& t = clipped.F[f];
    const Vec3 q = closestPointOnTriangle(inside, clipped.V[t[0]], clipped.V[t[1]], clipped.V[t[2]]);
    nearest[component[f]] = std::min(nearest[component[f]], (q - inside).squaredNorm());
  }
  const int keep = static_cast<int>(std::min_element(nearest.begin(), nearest.end()) - nearest.begin());
  TriMesh piece;
  std::vector<int> index(clipped.V.size(), -1);
  for (int f = 0; f < clipped.numFaces(); ++f) {
    if (component[f] != keep) continue;
    Face t = clipped.F[f];
    for (int& v : t) {
      if (index[v] < 0) index[v] = piece.numVertices(), piece.V.push_back(clipped.V[v]);
      v = index[v];
    }
    piece.F.push_back(t);
  }
  return piece;
}

// The region beyond a seam: the convex hull of its loop projected onto the
// loop's plane, grown by a twentieth of its size, swept along the outward
// normal by `length`. A closed, outward convex prism.
TriMesh seamPrism(const TriMesh& part, const std::vector<int>& loop, const Vec3& centre, const Vec3& normal,
                  double length) {
  const Vec3 u = normal.unitOrthogonal(), w = normal.cross(u);
  std::vector<Vec2> p;
  for (const int v : loop) p.emplace_back(u.dot(part.V[v] - centre), w.dot(part.V[v] - centre));
  const std::vector<Vec2> hull = convexHull(std::move(p));
  TriMesh prism;
  if (hull.size() < 3) return prism;
  Vec2 mid = Vec2::Zero();
  double size = 0.0;
  for (const Vec2& q : hull) mid += q / static_cast<double>(hull.size());
  for (const Vec2& q : hull) size = std::max(size, (q - mid).norm());
  const int n = static_cast<int>(hull.size());
  for (const Vec2& q : hull) {
    const Vec2 g = q + 0.05 * size * (q - mid).normalized();
    prism.V.push_back(centre + g.x() * u + g.y() * w);
  }
  for (int i = 0; i < n; ++i) prism.V.push_back(prism.V[i] + length * normal);
  for (int i = 1; i + 1 < n; ++i) {
    prism.F.push_back({0, i + 1, i});              // base, facing -normal
    prism.F.push_back({n, n + i, n + i + 1});      // top, facing +normal
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    prism.F.push_back({i, j, n + j});
    prism.F.push_back({i, n + j, n + i});
  }
  return prism;
}

bool clipBy(ExactMesh& m, const Vec3& centre, const Vec3& normal) {
  const ExactKernel::Plane_3 plane(ExactKernel::Point_3(centre.x(), centre.y(), centre.z()),
                                   ExactKernel::Vector_3(normal.x(), normal.y(), normal.z()));
  return CGAL::Polygon_mesh_processing::clip(m, plane, CGAL::parameters::clip_volume(true));
}

// A part's seam loops and what clipping and placing need of them, computed
// once per part (printParts) for both clipping variants.
struct PartSeams {
  std::vector<std::vector<int>> loops;         // boundaryLoops(part)
  std::vector<std::pair<Vec3, Vec3>> planes;   // per loop: centre and outward unit normal (loopPlane)
  double capArea = 0.0;                        // area of the loops' projections onto their planes
  double flatness = 0.0;                       // largest distance of a loop vertex from its plane
  Vec3 inside = Vec3::Zero();                  // centroid of the part face deepest inside all planes
};

PartSeams partSeams(const TriMesh& part) {
  PartSeams s;
  s.loops = boundaryLoops(part);
  for (const std::vector<int>& loop : s.loops) {
    const auto [centre, normal] = loopPlane(part, loop);
    s.planes.emplace_back(centre, normal);
    Vec3 newell = Vec3::Zero();
    for (size_t i = 0; i < loop.size(); ++i) newell += part.V[loop[i]].cross(part.V[loop[(i + 1) % loop.size()]]);
    s.capArea += 0.5 * newell.norm();
    for (const int v : loop) s.flatness = std::max(s.flatness, std::abs((part.V[v] - centre).dot(normal)));
  }
  double depth = -std::numeric_limits<double>::infinity();
  for (const Face& t : part.F) {
    const Vec3 c = (part.V[t[0]] + part.V[t[1]] + part.V[t[2]]) / 3.0;
    double d = std::numeric_limits<double>::infinity();
    for (const auto& [centre, normal] : s.planes) d = std::min(d, -(c - centre).dot(normal));
    if (d > depth) depth = d, s.inside = c;
  }
  return s;
}

// Sec 8.5's base planes made exact: the closed input clipped (CGAL, exact
// constructions) by the best plane of each of the part's seam loops, each
// keeping the part's side (`bounded`: only within a prism over the loop,
// seamPrism), and of what remains the component the part lies in. Neighbours clip by the same plane from the other side, so their pieces
// meet on it. Where a seam is not flat the piece gains or loses the band
// between the seam and its plane. A plane is infinite: what it keeps can
// stay joined to other parts' material, so while the piece's area exceeds
// 1.5 x (part + caps), the planes of other seams (`seams`: centre, normal)
// that do not cut the part clip it further. nullopt (and why) when the area
// still leaves [0.5, 1.5] x (part + caps) or CGAL fails.
std::optional<TriMesh> clippedPart(const TriMesh& whole, const TriMesh& part, const PartSeams& own,
                                   const std::vector<std::pair<Vec3, Vec3>>& seams, bool bounded, std::string* why) {
  const std::vector<std::vector<int>>& loops = own.loops;
  if (loops.empty()) return *why = "its boundary loops touch", std::nullopt;
  std::vector<std::pair<Vec3, Vec3>> planes = own.planes;
  for (const auto& plane : planes)
    if (!(plane.second.norm() > 0.0)) return *why = "a seam loop has no plane", std::nullopt;
  const double expected = meshArea(part) + own.capArea;
  ExactMesh m = toSurfaceMesh<ExactMesh>(whole);
  const auto box = boundingBox(whole);
  const double reach = 2.0 * (box[1] - box[0]).norm();
  // A flat seam's vertices lie on its plane, and cutting exactly through
  // them leaves CGAL a degenerate, non-manifold result; 1e-4 of the diagonal
  // beyond it the cut is generic (neighbours overlap by twice that).
  for (auto& [centre, normal] : planes) centre += 0.5e-4 * reach * normal;
  try {
    // bounded: what lies beyond each seam, near it (an infinite plane also
    // cuts far-away material the part is joined to); else the half-spaces.
    for (size_t l = 0; bounded && l < loops.size(); ++l) {
      const TriMesh prism = seamPrism(part, loops[l], planes[l].first, planes[l].second, reach);
      if (prism.F.empty()) return *why = "a seam loop has no area", std::nullopt;
      ExactMesh cutter = toSurfaceMesh<ExactMesh>(prism), out;
      if (!CGAL::Polygon_mesh_processing::corefine_and_compute_difference(m, cutter, out))
        return *why = "CGAL corefinement found no valid difference at a seam", std::nullopt;
      m = std::move(out);
    }
    for (size_t l = 0; !bounded && l < loops.size(); ++l)
      if (!clipBy(m, planes[l].first, planes[l].second)) return *why = "CGAL could not clip by a seam plane", std::nullopt;
    size_t next = 0;
    for (;;) {
      // canonicalOrder: CGAL's vertex order follows heap addresses.
      TriMesh piece = canonicalOrder(componentNear(fromSurfaceMesh(m), own.inside));  // the part's deepest face picks it
      const double area = meshArea(piece);
      if (area < 0.5 * expected) break;
      if (area <= 1.5 * expected) return piece;
      // Another seam's plane with the whole part on one side.
      bool clipped = false;
      for (; next < seams.size() && !clipped; ++next) {
        const auto& [centre, normal] = seams[next];
        double lo = 0.0, hi = 0.0;
        for (const Vec3& v : part.V) {
          const double s = (v - centre).dot(normal);
          lo = std::min(lo, s), hi = std::max(hi, s);
        }
        const double slack = 1e-9 * (1.0 + centre.norm());
        if (hi <= slack) clipped = clipBy(m, centre, normal);
        else if (lo >= -slack) clipped = clipBy(m, centre, -normal);
      }
      if (!clipped) {
        *why = "clipping by the seam planes gives a piece of " + std::to_string(area / expected) +
               " times the part's area with its caps";
        return std::nullopt;
      }
    }
  } catch (const std::exception& e) {
    return *why = std::string("CGAL clipping failed: ") + e.what(), std::nullopt;
  }
  *why = "clipping by the seam planes cuts the part";
  return std::nullopt;
}

// The part clipped from `whole` (clippedPart), placed and checked; nullopt
// (and why) when clipping fails or gives no valid solid.
std::optional<PrintPiece> clippedPiece(const TriMesh& whole, const TriMesh& part, const PartSeams& own,
                                       const Vec3& direction, const PrintSettings& settings,
                                       const std::vector<std::pair<Vec3, Vec3>>& seams, bool bounded,
                                       std::string* why) {
  const std::optional<TriMesh> solid = clippedPart(whole, part, own, seams, bounded, why);
  if (!solid) return std::nullopt;
  PrintPiece piece;
  piece.direction = direction.normalized();
  piece.method = bounded ? "clipped near the seams" : "clipped by the seam planes";
  piece.caps = static_cast<int>(own.loops.size());
  piece.capFlatness = own.flatness;
  std::vector<Vec3> capNormals;
  for (const auto& plane : own.planes) capNormals.push_back(plane.second);
  placePiece(*solid, capNormals, settings, piece);
  if (!piece.solidCheck.ok()) return *why = "the clipped piece is not a valid solid: " + piece.solidCheck.problem, std::nullopt;
  return piece;
}

// Clipped (near the seams or by whole planes, the valid one needing less
// support) when `whole` is given and that works, else capped.
PrintPiece printPiece(const TriMesh& part, const PartSeams& own, const Vec3& direction, const PrintSettings& settings,
                      const TriMesh* whole, const SolidQuery* query, const std::vector<std::pair<Vec3, Vec3>>& seams) {
  const bool open = !boundaryEdges(part).empty();
  std::string why = "the input is not a closed solid free of self-intersections";
  std::optional<PrintPiece> chosen;
  for (const bool bounded : {true, false}) {
    if (!whole || !open) break;
    std::string reason;
    std::optional<PrintPiece> piece = clippedPiece(*whole, part, own, direction, settings, seams, bounded, &reason);
    if (!piece) {
      if (bounded) why = reason;  // the first attempt's reason, the more telling one
      continue;
    }
    if (!chosen || lessSupport(piece->support, chosen->support)) chosen = std::move(piece);
  }
  if (!chosen) {
    chosen = closedPiece(part, direction, settings, query);
    chosen->method = "capped";
    if (open) chosen->problem = "not clipped: " + why + (chosen->problem.empty() ? "" : "; " + chosen->problem);
  }
  using Inexact = CGAL::Surface_mesh<CGAL::Exact_predicates_inexact_constructions_kernel::Point_3>;
  if (!chosen->solidCheck.ok() && CGAL::Polygon_mesh_processing::does_self_intersect(toSurfaceMesh<Inexact>(part)))
    chosen->problem += std::string(chosen->problem.empty() ? "" : "; ") +
                       "the part's own surface intersects itself (the input does there), which no cap mends";
  chosen->overhangFaces = printSupport(part, direction, settings).supportFaces;
  return std::move(*chosen);
}

}  // namespace

double PrintResult::supportArea() const {
  double a = 0.0;
  for (const PrintPiece& p : pieces) a += p.support.supportArea;
  return a;
}

bool PrintResult::supportFree() const {
  return std::all_of(pieces.begin(), pieces.end(), [](const PrintPiece& p) { return p.support.supportFree(); });
}

bool PrintResult::allSolid() const {
  return std::all_of(pieces.begin(), pieces.end(), [](const PrintPiece& p) { return p.solidCheck.ok(); });
}

PrintResult printParts(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                       const PrintSettings& settings, const TriMesh& whole, const Progress& progress) {
  PrintResult result;
  result.settings = settings;
  result.pieces.resize(parts.size());
  progress.report("print", 0.0);
  // Clipping needs the whole input as a valid solid: closed, no
  // self-intersections; the offset caps' rays need it closed.
  using Inexact = CGAL::Surface_mesh<CGAL::Exact_predicates_inexact_constructions_kernel::Point_3>;
  const bool closedInput = !whole.F.empty() && boundaryEdges(whole).empty();
  const bool solidInput =
      closedInput && !CGAL::Polygon_mesh_processing::does_self_intersect(toSurfaceMesh<Inexact>(whole));
  std::optional<SolidQuery> query;
  if (closedInput) query.emplace(whole);
  std::vector<PartSeams> own;
  std::vector<std::pair<Vec3, Vec3>> seams;  // every part's loops' planes
  for (const TriMesh& part : parts) {
    own.push_back(partSeams(part));
    seams.insert(seams.end(), own.back().planes.begin(), own.back().planes.end());
  }
  // Serial: CGAL's lazy exact kernel, which the clipping uses, is not thread-safe.
  for (size_t i = 0; i < parts.size(); ++i) {
    progress.checkCancel();
    result.pieces[i] = printPiece(parts[i], own[i], directions[i], settings, solidInput ? &whole : nullptr,
                                  closedInput ? &query.value() : nullptr, seams);
    progress.report("print", double(i + 1) / parts.size());
  }
  return result;
}

}  // namespace parting
