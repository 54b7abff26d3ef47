#include "core/build_volume.h"

#include "core/polygon_triangulation.h"

#include "core/errors.h"
#include "core/projection.h"

#include <Eigen/Eigenvalues>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <deque>
#include <limits>
#include <string>

namespace parting {

namespace {

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Akl-Toussaint: points strictly inside the polygon of the extreme points in 8
// directions are inside the hull; dropping them first makes the hull of a
// surface patch (mostly interior points) close to linear time.
std::vector<Vec2> prefilterHull(const std::vector<Vec2>& pts) {
  if (pts.size() < 16) return pts;
  const double dirs[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  Vec2 extreme[8];
  double best[8];
  std::fill(best, best + 8, -std::numeric_limits<double>::infinity());
  for (const Vec2& p : pts)
    for (int k = 0; k < 8; ++k) {
      const double s = dirs[k][0] * p.x() + dirs[k][1] * p.y();
      if (s > best[k]) best[k] = s, extreme[k] = p;
    }
  // Extremes shared by neighbouring directions would give zero-length edges, on
  // which no point is strictly inside: drop the repeats.
  std::vector<Vec2> poly;
  for (const Vec2& e : extreme)
    if (poly.empty() || e != poly.back()) poly.push_back(e);
  while (poly.size() > 1 && poly.back() == poly.front()) poly.pop_back();
  if (poly.size() < 3) return pts;
  std::vector<Vec2> kept;
  for (const Vec2& p : pts) {
    bool inside = true;
    for (size_t k = 0; k < poly.size() && inside; ++k) inside = cross2(poly[k], poly[(k + 1) % poly.size()], p) > 0.0;
    if (!inside) kept.push_back(p);
  }
  return kept;
}

Vec2 unitAt(double theta) { return {std::cos(theta), std::sin(theta)}; }

// Index of the hull vertex extreme in direction u, advanced from `start`
// counter-clockwise (the support point only moves forward as u turns CCW).
int advanceSupport(const std::vector<Vec2>& hull, int start, const Vec2& u) {
  const int h = static_cast<int>(hull.size());
  int j = start;
  for (int steps = 0; steps < h && hull[(j + 1) % h].dot(u) > hull[j].dot(u); ++steps) j = (j + 1) % h;
  return j;
}

int argmaxSupport(const std::vector<Vec2>& hull, const Vec2& u) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(hull.size()); ++i)
    if (hull[i].dot(u) > hull[best].dot(u)) best = i;
  return best;
}

// Orientations where one of the four calipers (X, Y and their opposites) changes
// its contact vertex: edge normal angles reduced modulo pi/2, in [0, pi].
std::vector<double> caliperBreakpoints(const std::vector<Vec2>& hull) {
  std::vector<double> breaks = {0.0, M_PI};
  const int h = static_cast<int>(hull.size());
  for (int i = 0; i < h; ++i) {
    const Vec2 e = hull[(i + 1) % h] - hull[i];
    double a = std::fmod(std::atan2(-e.x(), e.y()), M_PI / 2);
    if (a < 0) a += M_PI / 2;
    breaks.push_back(a);
    breaks.push_back(a + M_PI / 2);
  }
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  return breaks;
}

// Where R cos(theta - phi) crosses `limit`: the ends of the interval around phi
// where the width is too large (none if it never is).
void crossingAngles(const Vec2& q, double phiShift, double limit, std::vector<double>& out) {
  const double r = q.norm();
  if (!(r > limit)) return;
  const double phi = std::atan2(q.y(), q.x()) + phiShift, a = std::acos(limit / r);
  out.push_back(phi - a);
  out.push_back(phi + a);
}

// The points' convex hull in makeFrame(d) coordinates and their height range along d.
struct ProjectedHull {
  std::vector<Vec2> hull;
  double zlo = 0.0, zhi = 0.0;
};

ProjectedHull projectedHull(const std::vector<Vec3>& points, const Vec3& d) {
  ProjectedHull out;
  if (points.empty()) return out;
  const ProjectionFrame frame = makeFrame(d);
  out.zlo = std::numeric_limits<double>::infinity(), out.zhi = -out.zlo;
  std::vector<Vec2> pts;
  pts.reserve(points.size());
  for (const Vec3& p : points) {
    out.zlo = std::min(out.zlo, frame.height(p)), out.zhi = std::max(out.zhi, frame.height(p));
    pts.push_back(frame.project(p));
  }
  out.hull = convexHull(prefilterHull(pts));
  return out;
}

double hullWidth(const std::vector<Vec2>& hull, const Vec2& u) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec2& p : hull) lo = std::min(lo, p.dot(u)), hi = std::max(hi, p.dot(u));
  return hi - lo;
}

BuildVolumePlacement placeHull(const ProjectedHull& ph, const Vec3& size, double tol) {
  BuildVolumePlacement result;
  const std::vector<Vec2>& hull = ph.hull;
  if (hull.empty()) return result.fits = true, result;
  const double sx = size.x() * (1 + tol), sy = size.y() * (1 + tol);
  result.extent = {hullWidth(hull, {1, 0}), hullWidth(hull, {0, 1}), ph.zhi - ph.zlo};
  if (result.extent.z() > size.z() * (1 + tol)) return result;
  if (hull.size() < 2) return result.fits = result.extent.x() <= sx && result.extent.y() <= sy, result;

  const std::vector<double> breaks = caliperBreakpoints(hull);
  int sup[4] = {0, 0, 0, 0};  // contacts for X, Y, -X, -Y
  for (int c = 0; c < 4; ++c) sup[c] = argmaxSupport(hull, unitAt((breaks[0] + breaks[1]) / 2 + c * M_PI / 2));
  std::vector<double> candidates, inPiece;
  for (size_t k = 0; k + 1 < breaks.size(); ++k) {
    const double t0 = breaks[k], t1 = breaks[k + 1], mid = (t0 + t1) / 2;
    for (int c = 0; c < 4; ++c) sup[c] = advanceSupport(hull, sup[c], unitAt(mid + c * M_PI / 2));
    // On [t0, t1] the contacts are fixed, so widthX = qx . u(theta) and
    // widthY = qy . u(theta + pi/2): sinusoids. Outside the open intervals
    // where either exceeds its side the placement fits; the feasible set is
    // closed, so if it is not empty it contains t0, t1 or a crossing angle.
    const Vec2 qx = hull[sup[0]] - hull[sup[2]], qy = hull[sup[1]] - hull[sup[3]];
    candidates = {t0, t1};
    crossingAngles(qx, 0.0, sx, candidates);
    crossingAngles(qy, -M_PI / 2, sy, candidates);
    inPiece.clear();
    for (double theta : candidates) {
      while (theta < t0 - 1e-12) theta += 2 * M_PI;
      while (theta > t1 + 1e-12) theta -= 2 * M_PI;
      if (theta < t0 - 1e-12) continue;  // not in this piece
      inPiece.push_back(std::clamp(theta, t0, t1));
    }
    // A crossing angle evaluated in floating point can land a hair outside
    // the feasible set it bounds (both ends of a narrow feasible interval are
    // crossings), so the midpoints between consecutive candidates are tried
    // too: every open feasible interval contains one.
    std::sort(inPiece.begin(), inPiece.end());
    for (size_t i = 0, n = inPiece.size(); i + 1 < n; ++i) inPiece.push_back(0.5 * (inPiece[i] + inPiece[i + 1]));
    for (double theta : inPiece) {
      const Vec2 u = unitAt(theta), v(-u.y(), u.x());
      const double wx = qx.dot(u), wy = qy.dot(v);
      if (wx <= sx && wy <= sy) {
        result.fits = true;
        result.angle = theta;
        result.extent = {wx, wy, ph.zhi - ph.zlo};
        return result;
      }
    }
  }
  return result;
}

// Unit direction of the hull edge that is flush with the minimum-area
// enclosing rectangle (one side of it always is; rotating calipers, O(h)).
Vec2 minAreaRectangleAxis(const std::vector<Vec2>& hull) {
  const int h = static_cast<int>(hull.size());
  if (h < 2) return {1.0, 0.0};
  Vec2 best(1.0, 0.0);
  double bestArea = std::numeric_limits<double>::infinity();
  int hi = -1, lo = -1, back = -1;  // contacts: max along e, min along e, min along the outward normal
  for (int i = 0; i < h; ++i) {
    const Vec2 e = (hull[(i + 1) % h] - hull[i]).normalized(), n(e.y(), -e.x());
    hi = hi < 0 ? argmaxSupport(hull, e) : advanceSupport(hull, hi, e);
    lo = lo < 0 ? argmaxSupport(hull, -e) : advanceSupport(hull, lo, -e);
    back = back < 0 ? argmaxSupport(hull, -n) : advanceSupport(hull, back, -n);
    const double area = (hull[hi] - hull[lo]).dot(e) * (hull[i] - hull[back]).dot(n);
    if (area < bestArea) bestArea = area, best = e;
  }
  return best;
}

}  // namespace

BuildVolumePlacement placeInBuildVolume(const std::vector<Vec3>& points, const Vec3& d, const Vec3& size,
                                        double tol) {
  return placeHull(projectedHull(points, d), size, tol);
}

bool fitsBuildVolume(const std::vector<Vec3>& points, const Vec3& d, const Vec3& size, double tol) {
  return placeInBuildVolume(points, d, size, tol).fits;
}

std::vector<Vec3> faceSetVertices(const TriMesh& mesh, const std::vector<int>& faces) {
  std::vector<int> ids;
  ids.reserve(faces.size() * 3);
  for (int f : faces) ids.insert(ids.end(), mesh.F[f].begin(), mesh.F[f].end());
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<Vec3> pts;
  pts.reserve(ids.size());
  for (int v : ids) pts.push_back(mesh.V[v]);
  return pts;
}

namespace {

// What trimming reads, bundled: per-face areas are computed once for all sets.
struct TrimContext {
  const TriMesh& mesh;
  const MeshTopology& topo;
  const std::vector<double>& areas;
  const BuildVolumeOptions& options;
};

// A face in the set's frame: the bounding box of its vertices and its centroid.
struct FaceBox {
  Vec3 lo, hi, centroid;
  double area;
};

// Per-thread buffers for trimming, reused across sets and pieces.
struct TrimScratch {
  std::vector<int> local;        // per mesh face: entry index in the current piece, else -1
  std::vector<int> vertexStamp;  // per mesh vertex: tag of the last collection
  int tag = 0;
  std::vector<int> parent, comp;
  std::vector<std::array<Vec3, 3>> corners;  // per entry of the current piece: corners in makeFrame(d) coordinates
  std::vector<FaceBox> boxes;                // per entry of the current piece, in the candidate frame
  std::vector<double> grid;
};

std::vector<Vec3> pieceVertices(const TriMesh& mesh, const std::vector<int>& faces, TrimScratch& s) {
  ++s.tag;
  std::vector<Vec3> pts;
  for (int f : faces)
    for (int v : mesh.F[f])
      if (s.vertexStamp[v] != s.tag) s.vertexStamp[v] = s.tag, pts.push_back(mesh.V[v]);
  return pts;
}

int findRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];  // path halving
  return x;
}

// Edge-connected components of the entries of `set` with the same mark, for
// marks 1 (kept) and 0 (left) in one sweep; mark 2 (dropped) is skipped. Each
// component is a set with the same direction and flags, in smallest-face order.
// Union-find in entry (= face) order: sequential memory access, unlike a BFS.
void splitComponents(const TrimContext& c, const CandidateSet& set, const std::vector<char>& mark, TrimScratch& s,
                     std::vector<CandidateSet>* kept, std::vector<CandidateSet>* left) {
  const int n = static_cast<int>(set.faces.size());
  for (int i = 0; i < n; ++i) s.local[set.faces[i]] = i;
  std::vector<int>& parent = s.parent;
  parent.resize(n);
  for (int i = 0; i < n; ++i) {
    parent[i] = i;
    if (mark[i] == 2) continue;
    int root = i;
    for (int g : c.topo.faceNeighbors[set.faces[i]]) {
      const int j = g >= 0 ? s.local[g] : -1;
      if (j < 0 || j > i || mark[j] != mark[i]) continue;
      const int r = findRoot(parent, j);
      if (r == root) continue;
      parent[std::max(r, root)] = std::min(r, root);
      root = std::min(r, root);
    }
    parent[i] = root;
  }
  // Roots are the smallest entries of their components: number them in order.
  std::vector<char> compMark;
  s.comp.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    if (mark[i] == 2) continue;
    const int r = findRoot(parent, i);
    if (r == i) {
      s.comp[i] = static_cast<int>(compMark.size());
      compMark.push_back(mark[i]);
    } else {
      s.comp[i] = s.comp[r];  // r < i is numbered already
    }
  }
  for (int i = 0; i < n; ++i) s.local[set.faces[i]] = -1;
  std::vector<CandidateSet> comps(compMark.size());
  std::vector<int> size(compMark.size(), 0);
  for (int i = 0; i < n; ++i)
    if (s.comp[i] >= 0) ++size[s.comp[i]];
  for (size_t k = 0; k < comps.size(); ++k) {
    comps[k].direction = set.direction;
    comps[k].faces.reserve(size[k]);
    comps[k].flags.reserve(size[k]);
  }
  for (int i = 0; i < n; ++i) {
    if (s.comp[i] < 0) continue;
    CandidateSet& out = comps[s.comp[i]];
    out.faces.push_back(set.faces[i]);
    out.flags.push_back(set.flags[i]);
    out.area += c.areas[set.faces[i]];
  }
  for (size_t k = 0; k < comps.size(); ++k) (compMark[k] == 1 ? kept : left)->push_back(std::move(comps[k]));
}

// One gather per trimming step: each entry's corners in makeFrame(d)
// coordinates (u, v, height), so the candidate frames below are cheap
// sequential rotations instead of repeated random reads of the vertices.
void gatherCorners(const TrimContext& c, const CandidateSet& set, TrimScratch& s) {
  const ProjectionFrame frame = makeFrame(set.direction);
  s.corners.resize(set.faces.size());
  for (size_t i = 0; i < set.faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = c.mesh.V[c.mesh.F[set.faces[i]][k]];
      s.corners[i][k] = {frame.u.dot(p), frame.v.dot(p), frame.d.dot(p)};
    }
}

// Sec 4.2's frame: X along the major principal axis of the area-weighted
// projected centroids (in makeFrame(d) coordinates).
Vec2 principalAxis(const TrimContext& c, const CandidateSet& set, const TrimScratch& s) {
  Vec2 mean = Vec2::Zero();
  double total = 0.0;
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < set.faces.size(); ++i) {
    const Vec3 centroid = (s.corners[i][0] + s.corners[i][1] + s.corners[i][2]) / 3.0;
    const Vec2 p = centroid.head<2>();
    const double w = c.areas[set.faces[i]] + 1e-300;
    mean += w * p, total += w, second += w * p * p.transpose();
  }
  mean /= total;
  const Eigen::Matrix2d cov = second / total - mean * mean.transpose();
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvectors().col(1).normalized();
}

// Fills s.boxes in the frame X = axis, Y = d x X (both in makeFrame(d)
// coordinates), Z = d, and returns the set's box {lo, hi}.
std::array<Vec3, 2> frameBoxes(const TrimContext& c, const CandidateSet& set, const Vec2& axis, TrimScratch& s) {
  const Vec2 perp(-axis.y(), axis.x());
  s.boxes.resize(set.faces.size());
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (size_t i = 0; i < set.faces.size(); ++i) {
    FaceBox& box = s.boxes[i];
    Vec3 q[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = s.corners[i][k];
      q[k] = {axis.dot(p.head<2>()), perp.dot(p.head<2>()), p.z()};
    }
    box.lo = q[0].cwiseMin(q[1]).cwiseMin(q[2]), box.hi = q[0].cwiseMax(q[1]).cwiseMax(q[2]);
    box.centroid = (q[0] + q[1] + q[2]) / 3.0;
    box.area = c.areas[set.faces[i]];
    lo = lo.cwiseMin(box.lo), hi = hi.cwiseMax(box.hi);
  }
  return {lo, hi};
}

struct Window {
  double area = -1.0;      // area binned into the window's cells
  Vec3 lo = Vec3::Zero();  // box corner in the frame; the box is [lo, lo + limits]
};

struct AxisGrid {
  int cells = 1, window = 1;
  double origin = 0.0, step = 1.0;
};

AxisGrid axisGrid(double lo, double extent, double limit, const BuildVolumeOptions& o) {
  AxisGrid a;
  a.origin = lo;
  if (extent <= limit) return a;  // the box covers the set along this axis
  a.step = std::min(std::max(o.voxel, extent / std::max(1, o.maxCells)), limit);
  a.cells = std::max(1, static_cast<int>(std::ceil(extent / a.step)));
  a.window = std::clamp(static_cast<int>(std::floor(limit / a.step)), 1, a.cells);
  return a;
}

// Sec 4.2 "dynamic programming": face areas binned by centroid, 3D prefix
// sums, and every admissible cuboid position read in O(1).
Window bestWindow(const TrimContext& c, const std::array<Vec3, 2>& extent,
                  const Vec3& limits, TrimScratch& s) {
  AxisGrid g[3];
  for (int a = 0; a < 3; ++a) g[a] = axisGrid(extent[0][a], extent[1][a] - extent[0][a], limits[a], c.options);
  const int64_t nx = g[0].cells, ny = g[1].cells, nz = g[2].cells;
  if (nx * ny * nz > (int64_t(1) << 24))
    throw InputError("build volume " + std::to_string(limits.x()) + " x " + std::to_string(limits.y()) + " x " +
                     std::to_string(limits.z()) + " is too small for a face set (grid of " +
                     std::to_string(nx * ny * nz) + " voxels)");
  const int64_t sx = nx + 1, sy = ny + 1;
  auto at = [&](int64_t i, int64_t j, int64_t k) -> double& { return s.grid[(k * sy + j) * sx + i]; };
  s.grid.assign(sx * sy * (nz + 1), 0.0);
  const Vec3 inv(1.0 / g[0].step, 1.0 / g[1].step, 1.0 / g[2].step);
  for (const FaceBox& box : s.boxes) {
    int64_t idx[3];
    for (int a = 0; a < 3; ++a) {
      // Centroids lie at or above the origin, so truncation is floor here.
      const double t = (box.centroid[a] - g[a].origin) * inv[a];
      idx[a] = g[a].cells == 1 ? 0 : std::clamp<int64_t>(static_cast<int64_t>(t), 0, g[a].cells - 1);
    }
    at(idx[0] + 1, idx[1] + 1, idx[2] + 1) += box.area;
  }
  for (int64_t k = 1; k <= nz; ++k)
    for (int64_t j = 1; j <= ny; ++j)
      for (int64_t i = 1; i <= nx; ++i)
        at(i, j, k) += at(i - 1, j, k) + at(i, j - 1, k) + at(i, j, k - 1) - at(i - 1, j - 1, k) -
                       at(i - 1, j, k - 1) - at(i, j - 1, k - 1) + at(i - 1, j - 1, k - 1);
  Window best;
  const int wx = g[0].window, wy = g[1].window, wz = g[2].window;
  for (int64_t k = 0; k + wz <= nz; ++k)
    for (int64_t j = 0; j + wy <= ny; ++j)
      for (int64_t i = 0; i + wx <= nx; ++i) {
        const int64_t i1 = i + wx, j1 = j + wy, k1 = k + wz;
        const double sum = at(i1, j1, k1) - at(i, j1, k1) - at(i1, j, k1) - at(i1, j1, k) + at(i, j, k1) +
                           at(i, j1, k) + at(i1, j, k) - at(i, j, k);
        if (sum > best.area)
          best.area = sum,
          best.lo = {g[0].origin + i * g[0].step, g[1].origin + j * g[1].step, g[2].origin + k * g[2].step};
      }
  return best;
}

// Marks the entries whose three vertices lie in the box [lo, lo + limits]. A
// slack of a quarter of the tolerance on each side absorbs the round-off of
// the frame (a vertex exactly on a side of the box stays in) while the
// extents remain within the checker's relative tolerance.
std::vector<char> insideBox(const TrimScratch& s, const Window& w, const Vec3& limits, double tol) {
  const Vec3 slack = 0.25 * tol * limits;
  const Vec3 lo = w.lo - slack, hi = w.lo + limits + slack;
  std::vector<char> inside(s.boxes.size());
  for (size_t i = 0; i < s.boxes.size(); ++i)
    inside[i] = (s.boxes[i].lo.array() >= lo.array()).all() && (s.boxes[i].hi.array() <= hi.array()).all();
  return inside;
}

double keptArea(const TrimScratch& s, const std::vector<char>& mark) {
  double area = 0.0;
  for (size_t i = 0; i < mark.size(); ++i)
    if (mark[i]) area += s.boxes[i].area;
  return area;
}

// Marks for one trimming step: 1 = stays (in the best cuboid), 0 = leaves and
// is trimmed again, 2 = cannot fit the volume on its own in this direction.
// Candidate frames: the principal axes (Sec 4.2) and the minimum-area
// rectangle of the projected hull, which is exact for boxy parts where PCA is
// thrown off slightly by the triangulation; each with both X/Y assignments.
// The winner keeps the most area in whole faces, not just binned centroids.
std::vector<char> trimOnce(const TrimContext& c, const CandidateSet& set, const ProjectedHull& hull, TrimScratch& s) {
  const BuildVolumeOptions& o = c.options;
  gatherCorners(c, set, s);
  const Vec2 axes[2] = {principalAxis(c, set, s), minAreaRectangleAxis(hull.hull)};
  const Vec3 limits[2] = {o.size, Vec3(o.size.y(), o.size.x(), o.size.z())};
  std::vector<char> mark;
  double best = -1.0;
  for (const Vec2& axis : axes) {
    const std::array<Vec3, 2> extent = frameBoxes(c, set, axis, s);
    for (const Vec3& limit : limits) {
      std::vector<char> inside = insideBox(s, bestWindow(c, extent, limit, s), limit, o.tolerance);
      const double area = keptArea(s, inside);
      if (area > best) best = area, mark = std::move(inside);
    }
  }
  if (best > 0.0 || std::find(mark.begin(), mark.end(), 1) != mark.end()) return mark;
  // No face lies wholly in the best cuboid (faces as large as the volume):
  // make progress with the largest face that fits on its own.
  int chosen = -1;
  for (size_t i = 0; i < set.faces.size(); ++i) {
    const Face& t = c.mesh.F[set.faces[i]];
    if (!fitsBuildVolume({c.mesh.V[t[0]], c.mesh.V[t[1]], c.mesh.V[t[2]]}, set.direction, o.size, o.tolerance))
      mark[i] = 2;
    else if (chosen < 0 || c.areas[set.faces[i]] > c.areas[set.faces[chosen]])
      chosen = static_cast<int>(i);
  }
  if (chosen >= 0) mark[chosen] = 1;
  return mark;
}

std::vector<CandidateSet> trimSet(const TrimContext& c, CandidateSet set, TrimScratch& s) {
  std::vector<CandidateSet> out, left;
  std::deque<CandidateSet> work;
  work.push_back(std::move(set));
  while (!work.empty()) {
    CandidateSet piece = std::move(work.front());
    work.pop_front();
    const ProjectedHull hull = projectedHull(pieceVertices(c.mesh, piece.faces, s), piece.direction);
    if (placeHull(hull, c.options.size, c.options.tolerance).fits) {
      out.push_back(std::move(piece));
      continue;
    }
    // Kept components lie in one cuboid, so each fits; the rest is trimmed again.
    left.clear();
    splitComponents(c, piece, trimOnce(c, piece, hull, s), s, &out, &left);
    for (CandidateSet& l : left) work.push_back(std::move(l));
  }
  return out;
}

}  // namespace

std::vector<CandidateSet> trimToBuildVolume(const TriMesh& mesh, const MeshTopology& topo,
                                            std::vector<CandidateSet> sets, const BuildVolumeOptions& options,
                                            const Progress& progress) {
  if (!(options.size.array() < std::numeric_limits<double>::infinity()).any()) return sets;
  if ((options.size.array() <= 0.0).any() || options.size.hasNaN())
    throw InputError("build volume must have positive sides (got " + std::to_string(options.size.x()) + " x " +
                     std::to_string(options.size.y()) + " x " + std::to_string(options.size.z()) + ")");
  const std::vector<double> areas = faceAreas(mesh);
  const TrimContext context{mesh, topo, areas, options};
  std::vector<std::vector<CandidateSet>> pieces(sets.size());
  tbb::enumerable_thread_specific<TrimScratch> scratch([&] {
    TrimScratch s;
    s.local.assign(mesh.numFaces(), -1);
    s.vertexStamp.assign(mesh.numVertices(), 0);
    return s;
  });
  std::atomic<int> done{0};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, sets.size(), 1), [&](const tbb::blocked_range<size_t>& range) {
    TrimScratch& s = scratch.local();
    for (size_t i = range.begin(); i != range.end(); ++i) {
      progress.checkCancel();
      pieces[i] = trimSet(context, std::move(sets[i]), s);
      progress.report("build volume", double(++done) / sets.size());
    }
  });
  std::vector<CandidateSet> out;
  for (auto& p : pieces)
    for (CandidateSet& c : p) out.push_back(std::move(c));
  return out;
}

}  // namespace parting
