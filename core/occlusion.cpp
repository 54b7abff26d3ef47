// Occlusion marking in candidate sets (Sec 5, Eq. 7); see occlusion.h for
// the winding-number argument behind the boundary shortcut.
#include "core/occlusion.h"

#include "core/errors.h"
#include "core/overlap.h"
#include "core/projection.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>

namespace parting {

namespace {

/// A face counts as "front" for the shortcut only when d.A_f exceeds this
/// fraction of its magnitude scale; then its projected 2D triangle is surely
/// counter-clockwise. Anything closer to zero is treated as a back face, which
/// is always safe: back faces are tested against everything.
constexpr double kFrontMargin = 1e-11;

/// Per-call, per-face data shared read-only by all sets.
struct FaceData {
  std::vector<Vec3> areaVector;      ///< (b-a)x(c-a)
  std::vector<double> frontSlack;    ///< kFrontMargin * error scale of d.A_f
};

FaceData computeFaceData(const TriMesh& mesh) {
  FaceData data;
  const int nf = mesh.numFaces();
  data.areaVector.resize(nf);
  data.frontSlack.resize(nf);
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 4096), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f < r.end(); ++f) {
      const Vec3 &a = mesh.V[mesh.F[f][0]], &b = mesh.V[mesh.F[f][1]], &c = mesh.V[mesh.F[f][2]];
      const Vec3 e1 = b - a, e2 = c - a;
      data.areaVector[f] = e1.cross(e2);
      // Projected coordinates carry an error ~eps*|p|; the 2D determinant an
      // error ~eps*(|e1|+|e2|)*(|a|+|e1|+|e2|). The margin is far above that.
      const double le = e1.norm() + e2.norm();
      data.frontSlack[f] = kFrontMargin * le * (a.norm() + le);
    }
  });
  return data;
}

/// Half-edge F[face][slot] -> F[face][slot+1] whose opposite face is not in the set.
struct BoundaryEdge {
  int face, slot;
};

struct AngularItem {
  Vec2 q;     ///< the far end of an edge incident to the group point
  int chord;  ///< which pass through the point (in-edge and its successor)
};

/// Thread-local buffers, reused across sets: no allocation once warm.
struct Scratch {
  std::vector<int> entryOf;       ///< #F: 1 + entry index in the current set, 0 elsewhere (all 0 between sets)
  std::vector<int> boundaryOf;    ///< #F*3: boundary index of a half-edge, -1 elsewhere (between sets)
  std::vector<Vec2> proj;         ///< #V projected positions (only the needed ones are valid)
  std::vector<BoundaryEdge> boundary;
  std::vector<std::array<int, 2>> segments;
  std::vector<int> next, order, stack;
  std::vector<char> visited;
  std::vector<AngularItem> items;
  std::vector<Face> tris;
  std::vector<Face> againstTris;   ///< the against faces, indexed by againstQuery
  std::vector<int> againstEntry;   ///< their entries in the set
  std::vector<char> isAgainst;     ///< per entry: back face or entered by the boundary
  std::vector<int> found;
  std::vector<uint8_t> contact;   ///< per entry: segmentTriangleContact bits, kDegenerate
  std::vector<int> region, queue;
  std::vector<std::array<int, 3>> neighbourEntry;  ///< per entry: the entry across each edge, -1 outside the set
  std::vector<std::pair<int, int>> pairs;
  OverlapScratch overlap;
  SegmentQuery boundaryQuery;
  TriangleQuery faceQuery, againstQuery;
};

/// Everything one set's marking needs.
struct SetContext {
  const TriMesh& mesh;
  const MeshTopology& topo;
  const FaceData& data;
  const OcclusionOptions& options;
  ProjectionFrame frame;
  CandidateSet& set;
  Scratch& s;
  bool allProjected = false;

  int tail(const BoundaryEdge& b) const { return mesh.F[b.face][b.slot]; }
  int head(const BoundaryEdge& b) const { return mesh.F[b.face][(b.slot + 1) % 3]; }

  void projectFace(int f) {
    if (allProjected) return;
    for (int v : mesh.F[f]) s.proj[v] = frame.project(mesh.V[v]);
  }
  /// Large sets touch most vertices: projecting all once is cheaper than per face.
  void projectAllIfLarge() {
    if (3 * set.faces.size() < mesh.V.size()) return;
    for (size_t v = 0; v < mesh.V.size(); ++v) s.proj[v] = frame.project(mesh.V[v]);
    allProjected = true;
  }
};

void collectBoundary(SetContext& c) {
  Scratch& s = c.s;
  s.boundary.clear();
  for (int f : c.set.faces)
    for (int k = 0; k < 3; ++k) {
      const int g = c.topo.faceNeighbors[f][k];
      if (g >= 0 && s.entryOf[g]) continue;
      s.boundaryOf[3 * f + k] = static_cast<int>(s.boundary.size());
      s.boundary.push_back({f, k});
    }
}

void clearSetMarks(SetContext& c) {
  for (int f : c.set.faces) c.s.entryOf[f] = 0;
  for (const BoundaryEdge& b : c.s.boundary) c.s.boundaryOf[3 * b.face + b.slot] = -1;
}

/// The boundary half-edge that follows `b` at its head vertex, found by
/// rotating through the set's faces around that vertex (a pinch vertex of the
/// set is passed once per fan, as on the abstract surface). -1 if the mesh is
/// not consistently oriented there.
int successor(const SetContext& c, BoundaryEdge b) {
  const int v = c.head(b);
  for (int guard = 0; guard < 4096; ++guard) {
    const int k1 = (b.slot + 1) % 3;
    const int idx = c.s.boundaryOf[3 * b.face + k1];
    if (idx >= 0) return idx;
    const int g = c.topo.faceNeighbors[b.face][k1], e = c.topo.faceEdges[b.face][k1];
    int m = 0;
    while (m < 3 && c.topo.faceEdges[g][m] != e) ++m;
    if (m == 3 || c.mesh.F[g][(m + 1) % 3] != v) return -1;
    b = {g, m};
  }
  return -1;
}

/// Traces the boundary loops; false unless the successor map is a permutation
/// and at most one loop may be counter-clockwise (then s(p) <= 1). A loop whose
/// signed area is within its round-off bound counts as counter-clockwise.
bool atMostOneCcwLoop(SetContext& c) {
  Scratch& s = c.s;
  const int nb = static_cast<int>(s.boundary.size());
  s.next.resize(nb);
  for (int i = 0; i < nb; ++i)
    if ((s.next[i] = successor(c, s.boundary[i])) < 0) return false;
  s.visited.assign(nb, 0);
  int ccw = 0;
  for (int start = 0; start < nb; ++start) {
    if (s.visited[start]) continue;
    const Vec2 o = s.proj[c.tail(s.boundary[start])];
    double area = 0, magnitude = 0;
    int length = 0;
    for (int i = start; !s.visited[i]; i = s.next[i], ++length) {
      s.visited[i] = 1;
      const Vec2 p = s.proj[c.tail(s.boundary[i])] - o, q = s.proj[c.head(s.boundary[i])] - o;
      area += p.x() * q.y() - p.y() * q.x();
      magnitude += std::abs(p.x() * q.y()) + std::abs(p.y() * q.x());
      if (s.next[i] != start && s.visited[s.next[i]]) return false;  // not a permutation
    }
    const double bound = (length + 8) * 4 * std::numeric_limits<double>::epsilon() * magnitude;
    if (area > -bound && ++ccw > 1) return false;
  }
  return true;
}

/// At a point where the boundary passes several times (a pinch vertex, or
/// distinct vertices with equal projections) the passes must not cross: in
/// angular order the (in-edge, out-edge) pairs must form a non-crossing
/// matching. Then every loop is weakly simple and its winding is 0 or +-1.
bool passesDoNotCross(SetContext& c, const Vec2& p, const int* group, int count) {
  Scratch& s = c.s;
  s.items.clear();
  for (int i = 0; i < count; ++i) {
    const int h = group[i];
    s.items.push_back({s.proj[c.tail(s.boundary[h])], i});
    s.items.push_back({s.proj[c.head(s.boundary[s.next[h]])], i});
  }
  auto upper = [&](const Vec2& q) { return q.y() > p.y() || (q.y() == p.y() && q.x() > p.x()); };
  auto before = [&](const AngularItem& a, const AngularItem& b) {
    const bool ua = upper(a.q), ub = upper(b.q);
    if (ua != ub) return ua;
    return orientation2D(p, a.q, b.q) > 0;
  };
  std::sort(s.items.begin(), s.items.end(), before);
  for (size_t i = 0; i < s.items.size(); ++i) {
    const AngularItem &a = s.items[i], &b = s.items[(i + 1) % s.items.size()];
    if (upper(a.q) == upper(b.q) && orientation2D(p, a.q, b.q) == 0) return false;  // same direction twice
  }
  s.stack.clear();
  for (const AngularItem& item : s.items) {
    if (!s.stack.empty() && s.stack.back() == item.chord)
      s.stack.pop_back();
    else
      s.stack.push_back(item.chord);
  }
  return s.stack.empty();
}

bool pinchesAreNonCrossing(SetContext& c) {
  Scratch& s = c.s;
  const int nb = static_cast<int>(s.boundary.size());
  s.order.resize(nb);
  for (int i = 0; i < nb; ++i) s.order[i] = i;
  auto headPoint = [&](int i) -> const Vec2& { return s.proj[c.head(s.boundary[i])]; };
  std::sort(s.order.begin(), s.order.end(), [&](int a, int b) {
    const Vec2 &pa = headPoint(a), &pb = headPoint(b);
    return pa.x() != pb.x() ? pa.x() < pb.x() : pa.y() < pb.y();
  });
  for (int i = 0; i < nb;) {
    int j = i + 1;
    while (j < nb && headPoint(s.order[j]) == headPoint(s.order[i])) ++j;
    if (j - i > 1 && !passesDoNotCross(c, headPoint(s.order[i]), s.order.data() + i, j - i)) return false;
    i = j;
  }
  return true;
}

/// Projects the boundary into s.segments; false if an edge projects to a
/// point (an edge along d: it has no direction at its ends).
bool projectBoundary(SetContext& c) {
  Scratch& s = c.s;
  s.segments.clear();
  bool proper = true;
  for (const BoundaryEdge& b : s.boundary) {
    const int t = c.tail(b), h = c.head(b);
    if (!c.allProjected) s.proj[t] = c.frame.project(c.mesh.V[t]), s.proj[h] = c.frame.project(c.mesh.V[h]);
    proper = proper && s.proj[t] != s.proj[h];
    s.segments.push_back({t, h});
  }
  return proper;
}

/// Whether the boundary alone proves s(p) <= 1 everywhere (occlusion.h).
bool boundaryAllowsShortcut(SetContext& c) {
  Scratch& s = c.s;
  findIntersectingSegments(s.proj, s.segments, s.overlap, s.pairs);
  if (!s.pairs.empty()) return false;  // (C2) fails
  return atMostOneCcwLoop(c) && pinchesAreNonCrossing(c);
}

/// Height along d of face f's plane above the 2D point x (barycentric).
double heightAt(const SetContext& c, int f, const Vec2& x) {
  const Face& F = c.mesh.F[f];
  const Vec2 &a = c.s.proj[F[0]], &b = c.s.proj[F[1]], &p = c.s.proj[F[2]];
  const double det = (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x();
  const Vec2 r = x - a;
  const double l1 = (r.x() * (p - a).y() - r.y() * (p - a).x()) / det;
  const double l2 = ((b - a).x() * r.y() - (b - a).y() * r.x()) / det;
  const double h0 = c.frame.height(c.mesh.V[F[0]]);
  return h0 + l1 * (c.frame.height(c.mesh.V[F[1]]) - h0) + l2 * (c.frame.height(c.mesh.V[F[2]]) - h0);
}

/// A point inside the overlap of faces f and g: the vertex mean of f clipped
/// by g's half-planes (Sutherland-Hodgman, fixed buffers); f's centroid if
/// round-off empties the clip.
Vec2 overlapPoint(const SetContext& c, int f, int g) {
  std::array<Vec2, 12> poly, out;
  int n = 3;
  for (int k = 0; k < 3; ++k) poly[k] = c.s.proj[c.mesh.F[f][k]];
  const Vec2 centroid = (poly[0] + poly[1] + poly[2]) / 3;
  const Face& G = c.mesh.F[g];
  const double sg = orientation2D(c.s.proj[G[0]], c.s.proj[G[1]], c.s.proj[G[2]]);
  for (int k = 0; k < 3 && n > 0; ++k) {
    const Vec2 &e0 = c.s.proj[G[k]], &e1 = c.s.proj[G[(k + 1) % 3]];
    auto side = [&](const Vec2& x) { return sg * ((e1 - e0).x() * (x - e0).y() - (e1 - e0).y() * (x - e0).x()); };
    int m = 0;
    for (int i = 0; i < n && m + 2 <= int(out.size()); ++i) {
      const Vec2 &x = poly[i], &y = poly[(i + 1) % n];
      const double sx = side(x), sy = side(y);
      if (sx >= 0) out[m++] = x;
      if ((sx >= 0) != (sy >= 0)) out[m++] = x + (y - x) * (sx / (sx - sy));
    }
    n = m;
    std::copy(out.begin(), out.begin() + m, poly.begin());
  }
  if (n == 0) return centroid;
  Vec2 mean = Vec2::Zero();
  for (int i = 0; i < n; ++i) mean += poly[i];
  return mean / n;
}

/// Full pairwise test on the set (grid broad phase, exact narrow phase).
void markFull(SetContext& c) {
  Scratch& s = c.s;
  s.tris.clear();
  for (int f : c.set.faces) {
    c.projectFace(f);
    s.tris.push_back(c.mesh.F[f]);
  }
  findOverlappingTriangles(s.proj, s.tris, s.overlap, s.pairs);
  for (const auto& [i, j] : s.pairs) {
    if (c.options.markBoth) {
      c.set.flags[i] |= kOccluded;
      c.set.flags[j] |= kOccluded;
      continue;
    }
    // Sec 5: the occluded face is the one lower along d where they overlap.
    const int f = c.set.faces[i], g = c.set.faces[j];
    const Vec2 x = overlapPoint(c, f, g);
    const double hf = heightAt(c, f, x), hg = heightAt(c, g, x);
    if (hf <= hg) c.set.flags[i] |= kOccluded;
    if (hg <= hf) c.set.flags[j] |= kOccluded;
  }
}

constexpr uint8_t kDegenerate = 16;  ///< contact bit: zero projected area (overlaps nothing)
constexpr uint8_t kNoRegion = kContactInterior | kDegenerate;

/// Indexes all faces of the set (projected) in s.faceQuery, entry order.
void indexFaces(SetContext& c) {
  Scratch& s = c.s;
  s.tris.clear();
  for (int f : c.set.faces) {
    c.projectFace(f);
    s.tris.push_back(c.mesh.F[f]);
  }
  s.faceQuery.build(s.proj, s.tris);
}

/// Contact bits per entry: which faces' interiors (kContactInterior) and
/// edges (kContactEdge0 << k) a projected boundary segment meets; kDegenerate
/// for zero area.
///
/// A boundary edge through the interior of face f overlaps f with the face g
/// it bounds: f covers a disk around the contact point, g (non-degenerate)
/// part of every disk around a point of its edge. Both are marked here, which
/// spares most dirty faces their search in markAgainstPairs.
void findBoundaryContacts(SetContext& c) {
  Scratch& s = c.s;
  const size_t n = c.set.faces.size();
  s.contact.assign(n, 0);
  for (size_t i = 0; i < n; ++i)
    if (s.faceQuery.sign(static_cast<int>(i)) == 0) s.contact[i] = kDegenerate;
  for (size_t b = 0; b < s.segments.size(); ++b) {
    const Vec2 &p = s.proj[s.segments[b][0]], &q = s.proj[s.segments[b][1]];
    const int owner = s.entryOf[s.boundary[b].face] - 1;
    s.found.clear();
    s.faceQuery.candidates(p.cwiseMin(q), p.cwiseMax(q), s.found);
    for (int i : s.found) {
      const Face& t = s.tris[i];
      const Vec2 corners[3] = {s.proj[t[0]], s.proj[t[1]], s.proj[t[2]]};
      const uint8_t bits = segmentTriangleContact(p, q, corners, s.faceQuery.sign(i));
      s.contact[i] |= bits;
      if ((bits & kContactInterior) && s.faceQuery.sign(owner) != 0) {
        c.set.flags[i] |= kOccluded;
        c.set.flags[owner] |= kOccluded;
      }
    }
  }
}

/// A point strictly inside face f's projection, if its centroid is one.
bool interiorPoint(const SetContext& c, int f, Vec2* p) {
  const Face& t = c.mesh.F[f];
  const Vec2 &a = c.s.proj[t[0]], &b = c.s.proj[t[1]], &q = c.s.proj[t[2]];
  const int sign = orientation2D(a, b, q);
  *p = (a + b + q) / 3;
  return sign != 0 && orientation2D(a, b, *p) == sign && orientation2D(b, q, *p) == sign &&
         orientation2D(q, a, *p) == sign;
}

/// Grows the region of entry `seed` over faces whose interiors and shared
/// edges meet no boundary segment; leaves its entries in s.queue.
void growRegion(SetContext& c, int seed, int id) {
  Scratch& s = c.s;
  s.region[seed] = id;
  s.queue.clear();
  s.queue.push_back(seed);
  for (size_t q = 0; q < s.queue.size(); ++q) {
    const int i = s.queue[q];
    for (int k = 0; k < 3; ++k) {
      if (s.contact[i] & (kContactEdge0 << k)) continue;
      const int j = s.neighbourEntry[i][k];
      if (j < 0 || s.region[j] >= 0 || (s.contact[j] & kNoRegion)) continue;
      s.region[j] = id;
      s.queue.push_back(j);
    }
  }
}

/// The winding number s(p) is constant on a region of faces that no boundary
/// segment enters (it changes only across the boundary), and c(p) >= s(p):
/// a region with s >= 2 is occluded throughout. Faces the boundary enters
/// ("dirty") are left to the exact pair tests: sets isAgainst for them.
void markByWinding(SetContext& c) {
  Scratch& s = c.s;
  const int n = static_cast<int>(c.set.faces.size());
  findBoundaryContacts(c);
  s.boundaryQuery.build(s.proj, s.segments);
  s.region.assign(n, -1);
  // The regions grow in breadth-first order, which jumps about the mesh: the
  // entries' neighbours are read once, in face order (the set is sorted), so
  // the growing reads only this compact table (skull x4, 400k faces: the
  // stage 15.4 s -> 14.4 s; the mesh-wide lookups were its hottest load).
  s.neighbourEntry.resize(n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      const int g = c.topo.faceNeighbors[c.set.faces[i]][k];
      s.neighbourEntry[i][k] = g >= 0 ? s.entryOf[g] - 1 : -1;
    }
  int regions = 0;
  for (int seed = 0; seed < n; ++seed) {
    if (s.contact[seed] & kContactInterior) s.isAgainst[seed] = 1;
    if (s.region[seed] >= 0 || (s.contact[seed] & kNoRegion)) continue;
    growRegion(c, seed, regions++);
    Vec2 p;
    bool found = false;
    for (size_t q = 0; q < s.queue.size() && !found; ++q) found = interiorPoint(c, c.set.faces[s.queue[q]], &p);
    const int winding = found ? s.boundaryQuery.windingNumber(p) : 0;
    for (int i : s.queue) {
      if (!found) s.isAgainst[i] = 1;  // no safe sample point: test exactly
      if (winding >= 2) c.set.flags[i] |= kOccluded;
    }
  }
}

/// Exact tests where the winding argument does not decide. A face is
/// occluded iff it overlaps another face of the set, and two faces that are
/// neither "against" (back: d.n < 0 or nearly 0; dirty) can only overlap
/// inside regions with s >= 2, which are marked already. So every face still
/// unmarked needs one overlapping partner, searched among all faces for an
/// against face and among the against faces for any other, and each search
/// stops at its first hit (marking both). Near a fold seen edge-on dozens of
/// boxes pile up; most faces there are settled by a test or two.
void markAgainstPairs(SetContext& c) {
  Scratch& s = c.s;
  const int n = static_cast<int>(c.set.faces.size());
  auto occluded = [&](int i) { return (c.set.flags[i] & kOccluded) != 0; };
  auto mark = [&](int i, int j) { c.set.flags[i] |= kOccluded, c.set.flags[j] |= kOccluded; };
  s.againstTris.clear();
  s.againstEntry.clear();
  for (int a = 0; a < n; ++a) {
    if (!s.isAgainst[a] || s.faceQuery.sign(a) == 0) continue;
    s.againstTris.push_back(s.tris[a]);
    s.againstEntry.push_back(a);
    if (occluded(a)) continue;
    const int j = s.faceQuery.firstOverlap(s.tris[a], s.faceQuery.sign(a), a);
    if (j >= 0) mark(a, j);
  }
  if (s.againstTris.empty()) return;
  s.againstQuery.build(s.proj, s.againstTris);
  for (int x = 0; x < n; ++x) {
    if (s.isAgainst[x] || occluded(x) || s.faceQuery.sign(x) == 0) continue;
    const int k = s.againstQuery.firstOverlap(s.tris[x], s.faceQuery.sign(x));
    if (k >= 0) mark(x, s.againstEntry[k]);
  }
}

/// Flags the back faces (d.A_f not clearly positive) as "against"; returns their count.
int flagBackFaces(SetContext& c) {
  int count = 0;
  for (size_t i = 0; i < c.set.faces.size(); ++i) {
    const int f = c.set.faces[i];
    if (c.frame.d.dot(c.data.areaVector[f]) > c.data.frontSlack[f]) continue;
    c.s.isAgainst[i] = 1;
    ++count;
  }
  return count;
}

void validateSet(const CandidateSet& set, size_t index, int numFaces) {
  if (set.flags.size() != set.faces.size())
    throw InputError("candidate set " + std::to_string(index) + ": " + std::to_string(set.flags.size()) +
                     " flags for " + std::to_string(set.faces.size()) + " faces");
  for (int f : set.faces)
    if (f < 0 || f >= numFaces)
      throw InputError("candidate set " + std::to_string(index) + ": face " + std::to_string(f) + " out of range");
}

/// Marks one set; returns true when its boundary alone decided it (simple,
/// at most one counter-clockwise loop).
bool markSet(SetContext& c) {
  for (uint8_t& flag : c.set.flags) flag &= static_cast<uint8_t>(~kOccluded);
  const int n = static_cast<int>(c.set.faces.size());
  if (n == 0) return true;
  for (int i = 0; i < n; ++i) c.s.entryOf[c.set.faces[i]] = i + 1;
  collectBoundary(c);
  c.projectAllIfLarge();
  const bool properEdges = projectBoundary(c);
  bool decided = false;
  if (!c.options.markBoth || !c.options.shortcut) {
    markFull(c);
  } else {
    decided = properEdges && boundaryAllowsShortcut(c);
    c.s.isAgainst.assign(n, 0);
    const int back = flagBackFaces(c);
    if (!decided || back > 0) {
      indexFaces(c);
      if (!decided) markByWinding(c);
      markAgainstPairs(c);
    }
  }
  clearSetMarks(c);
  return decided;
}

}  // namespace

void markOccludedFaces(const TriMesh& mesh, const MeshTopology& topo, std::vector<CandidateSet>& sets,
                       const OcclusionOptions& options, const Progress& progress, OcclusionStats* stats) {
  for (size_t i = 0; i < sets.size(); ++i) validateSet(sets[i], i, mesh.numFaces());
  const FaceData data = computeFaceData(mesh);
  tbb::enumerable_thread_specific<Scratch> scratches([&] {
    Scratch s;
    s.entryOf.assign(mesh.numFaces(), 0);
    s.boundaryOf.assign(3 * size_t(mesh.numFaces()), -1);
    s.proj.assign(mesh.V.size(), Vec2::Zero());
    return s;
  });
  std::atomic<int64_t> done{0}, shortcut{0}, tests{0}, occluded{0};
  progress.report("occlusion", 0.0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, sets.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    Scratch& s = scratches.local();
    for (size_t i = r.begin(); i < r.end(); ++i) {
      progress.checkCancel();
      SetContext c{mesh, topo, data, options, makeFrame(sets[i].direction), sets[i], s};
      const int64_t testsBefore = s.overlap.exactTests + s.faceQuery.exactTests();
      if (markSet(c)) shortcut.fetch_add(1, std::memory_order_relaxed);
      tests.fetch_add(s.overlap.exactTests + s.faceQuery.exactTests() - testsBefore, std::memory_order_relaxed);
      occluded.fetch_add(std::count_if(c.set.flags.begin(), c.set.flags.end(),
                                       [](uint8_t flag) { return (flag & kOccluded) != 0; }),
                         std::memory_order_relaxed);
      const int64_t n = done.fetch_add(1, std::memory_order_relaxed) + 1;
      progress.report("occlusion", double(n) / sets.size());
    }
  });
  if (stats) {
    stats->setsScanned = static_cast<int64_t>(sets.size());
    stats->setsShortcut = shortcut.load();
    stats->pairsTested = tests.load();
    stats->occludedEntries = occluded.load();
  }
}

std::vector<std::pair<int, int>> overlappingFacePairs(const TriMesh& mesh, const std::vector<int>& faces,
                                                      const Vec3& d) {
  const ProjectionFrame frame = makeFrame(d);
  std::vector<Vec2> proj(mesh.V.size(), Vec2::Zero());
  std::vector<char> used(mesh.V.size(), 0);
  std::vector<Face> tris;
  tris.reserve(faces.size());
  for (int f : faces) {
    if (f < 0 || f >= mesh.numFaces()) throw InputError("overlappingFacePairs: face " + std::to_string(f) + " out of range");
    for (int v : mesh.F[f])
      if (!used[v]) used[v] = 1, proj[v] = frame.project(mesh.V[v]);
    tris.push_back(mesh.F[f]);
  }
  std::vector<std::pair<int, int>> pairs = findOverlappingTriangles(proj, tris);
  for (auto& [i, j] : pairs) {
    i = faces[i], j = faces[j];
    if (i > j) std::swap(i, j);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace parting
