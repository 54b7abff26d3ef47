// Exact 2D predicates and the grid broad phase of core/overlap.h.
#include "core/overlap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace parting {
namespace {

using V = Vec2;

// Checks every vertex order and both triangle orders give the same answer.
bool overlapAllOrders(V a0, V a1, V a2, V b0, V b1, V b2) {
  const bool r = trianglesOverlap2D(a0, a1, a2, b0, b1, b2);
  EXPECT_EQ(r, trianglesOverlap2D(b0, b1, b2, a0, a1, a2));
  EXPECT_EQ(r, trianglesOverlap2D(a2, a1, a0, b0, b1, b2));  // reversed orientation
  EXPECT_EQ(r, trianglesOverlap2D(a1, a2, a0, b2, b1, b0));
  return r;
}

TEST(TrianglesOverlap2D, DisjointAndNested) {
  EXPECT_FALSE(overlapAllOrders({0, 0}, {1, 0}, {0, 1}, {2, 0}, {3, 0}, {2, 1}));
  EXPECT_TRUE(overlapAllOrders({0, 0}, {4, 0}, {0, 4}, {1, 1}, {2, 1}, {1, 2}));  // b inside a
  EXPECT_TRUE(overlapAllOrders({0, 0}, {1, 0}, {0, 1}, {0, 0}, {1, 0}, {0, 1}));  // identical
  // Star of David: no vertex inside the other, edges cross.
  EXPECT_TRUE(overlapAllOrders({0, 0}, {2, 0}, {1, 1.8}, {0, 1.2}, {2, 1.2}, {1, -0.6}));
}

TEST(TrianglesOverlap2D, SharedEdge) {
  // Opposite sides of the shared edge: a proper mesh neighbour, no overlap.
  EXPECT_FALSE(overlapAllOrders({0, 0}, {1, 0}, {0, 1}, {1, 0}, {0, 0}, {0.5, -1}));
  // Folded onto the same side: overlap.
  EXPECT_TRUE(overlapAllOrders({0, 0}, {1, 0}, {0, 1}, {1, 0}, {0, 0}, {0.5, 0.2}));
  // Same side, different apex: still overlaps.
  EXPECT_TRUE(overlapAllOrders({0, 0}, {1, 0}, {0, 1}, {0, 0}, {1, 0}, {1, 1}));
}

TEST(TrianglesOverlap2D, SharedVertexAndTouching) {
  // One shared vertex, otherwise apart.
  EXPECT_FALSE(overlapAllOrders({0, 0}, {1, 0}, {0, 1}, {0, 0}, {-1, 0}, {0, -1}));
  // One shared vertex (exactly equal coordinates), overlapping elsewhere.
  EXPECT_TRUE(overlapAllOrders({0, 0}, {2, 0}, {0, 2}, {0, 0}, {2, 1}, {1, 2}));
  // Touching along part of an edge, opposite sides.
  EXPECT_FALSE(overlapAllOrders({0, 0}, {2, 0}, {1, 1}, {0.5, 0}, {1.5, 0}, {1, -3}));
  // A vertex touching the other's edge from outside.
  EXPECT_FALSE(overlapAllOrders({0, 0}, {2, 0}, {1, 1}, {1, 0}, {2, -1}, {0, -1}));
  // Corner to corner: one shared vertex, the other triangle entirely beside it.
  EXPECT_FALSE(overlapAllOrders({0, 0}, {1, 0}, {0, 1}, {1, 0}, {2, 0}, {1, -1}));
}

TEST(TrianglesOverlap2D, DegenerateNeverOverlaps) {
  // Zero-area triangle (segment) lying across a proper triangle.
  EXPECT_FALSE(overlapAllOrders({-1, 0.2}, {0.5, 0.2}, {2, 0.2}, {0, 0}, {1, 0}, {0, 1}));
  EXPECT_FALSE(overlapAllOrders({0.1, 0.1}, {0.1, 0.1}, {0.1, 0.1}, {0, 0}, {1, 0}, {0, 1}));
  EXPECT_FALSE(overlapAllOrders({0, 0}, {1, 1}, {2, 2}, {0, 0}, {1, 1}, {2, 2}));
}

TEST(TrianglesOverlap2D, NearDegenerateSlivers) {
  // A sliver of height 1e-300 still has positive area and overlaps what covers it.
  EXPECT_TRUE(overlapAllOrders({0, 0}, {1, 0}, {0.5, 1e-300}, {0, -1}, {1, -1}, {0.5, 1}));
  // Sliver whose apex is 1 ulp above the neighbour's edge line, same side: overlaps.
  const double up = std::nextafter(0.0, 1.0);
  EXPECT_TRUE(overlapAllOrders({0, 0}, {1, 0}, {0, 1}, {0, 0}, {1, 0}, {0.5, up}));
  // Apex 1 ulp below: opposite sides of the shared edge, no overlap.
  EXPECT_FALSE(overlapAllOrders({0, 0}, {1, 0}, {0, 1}, {0, 0}, {1, 0}, {0.5, -up}));
  // A vertex exactly on the interior of a non-axis edge (y = x/2), from outside: touching only.
  EXPECT_FALSE(overlapAllOrders({0, 0}, {2, 1}, {2, 0}, {1, 0.5}, {0, 1}, {0, 0.5}));
  // The same vertex 1 ulp across that edge: a tiny positive-area overlap.
  EXPECT_TRUE(overlapAllOrders({0, 0}, {2, 1}, {2, 0}, {1, std::nextafter(0.5, 0.0)}, {0, 1}, {0, 0.5}));
  // Rounding-prone coordinates: 0.1 + 0.2 style, edge shared exactly, opposite sides.
  EXPECT_FALSE(overlapAllOrders({0.1, 0.7}, {0.3, 0.1}, {0.9, 0.9}, {0.3, 0.1}, {0.1, 0.7}, {0.1 + 1e-17, 0.1}));
}

TEST(SegmentsIntersect2D, Cases) {
  EXPECT_TRUE(segmentsIntersect2D({0, 0}, {2, 2}, {0, 2}, {2, 0}));    // proper crossing
  EXPECT_FALSE(segmentsIntersect2D({0, 0}, {1, 0}, {0, 1}, {1, 1}));   // parallel
  EXPECT_FALSE(segmentsIntersect2D({0, 0}, {1, 0}, {1, 0}, {1, 1}));   // shared endpoint
  EXPECT_FALSE(segmentsIntersect2D({0, 0}, {1, 0}, {1, 0}, {2, 0}));   // collinear, shared endpoint only
  EXPECT_TRUE(segmentsIntersect2D({0, 0}, {2, 0}, {1, 0}, {1, 1}));    // T junction
  EXPECT_TRUE(segmentsIntersect2D({0, 0}, {2, 0}, {1, 0}, {3, 0}));    // collinear overlap
  EXPECT_TRUE(segmentsIntersect2D({0, 0}, {2, 0}, {0, 0}, {1, 0}));    // collinear overlap with a shared end
  EXPECT_TRUE(segmentsIntersect2D({0, 0}, {2, 0}, {2, 0}, {0, 0}));    // the same edge twice
  EXPECT_FALSE(segmentsIntersect2D({0, 0}, {1, 0}, {2, 0}, {3, 0}));   // collinear, disjoint
  EXPECT_TRUE(segmentsIntersect2D({0, 0}, {0, 2}, {0, 1}, {0, 3}));    // vertical collinear overlap
  EXPECT_TRUE(segmentsIntersect2D({0, 0}, {2, 0}, {1, 0}, {1, 0}));    // point inside a segment
  EXPECT_FALSE(segmentsIntersect2D({0, 0}, {2, 0}, {2, 0}, {2, 0}));   // point at a shared end
  EXPECT_FALSE(segmentsIntersect2D({0, 0}, {2, 0}, {1, 1e-300}, {1, 5}));  // just above
  EXPECT_TRUE(segmentsIntersect2D({0, 0}, {2, 0}, {1, -1e-300}, {1, 5}));  // just through
  EXPECT_FALSE(segmentsIntersect2D({0, 0}, {1, 1}, {1, 1}, {2, 0}));   // shared vertex of a polyline
  // Two distinct edges ending in the same point (a pinch): shared coordinates, no intersection.
  EXPECT_FALSE(segmentsIntersect2D({0, 0}, {1, 1}, {2, 2}, {1, 1}));
}

// Reference for the interior bit on integer points: clip the segment's
// parameter t in [0, 1] exactly against the three open half-planes.
bool segmentMeetsOpenInteriorReference(const int64_t* s0, const int64_t* s1, const int64_t (*t)[2]) {
  auto cross = [](const int64_t* a, const int64_t* b, const int64_t* p) {
    return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
  };
  const int64_t area = cross(t[0], t[1], t[2]);
  if (area == 0) return false;
  const int64_t sign = area > 0 ? 1 : -1;
  // Bounds as fractions num/den (den > 0) with an "open" flag.
  int64_t loNum = 0, loDen = 1, hiNum = 1, hiDen = 1;
  bool loOpen = false, hiOpen = false;
  for (int k = 0; k < 3; ++k) {
    const int64_t g0 = sign * cross(t[k], t[(k + 1) % 3], s0), g1 = sign * cross(t[k], t[(k + 1) % 3], s1);
    if (g0 == g1) {
      if (g0 <= 0) return false;
      continue;
    }
    // g(t) = g0 + t (g1 - g0) > 0 at t vs r = -g0 / (g1 - g0).
    int64_t num = -g0, den = g1 - g0;
    const bool rising = den > 0;
    if (den < 0) num = -num, den = -den;
    if (rising) {
      const int64_t c = num * loDen - loNum * den;  // r vs lo
      if (c > 0 || (c == 0 && !loOpen)) loNum = num, loDen = den, loOpen = true;
    } else {
      const int64_t c = num * hiDen - hiNum * den;  // r vs hi
      if (c < 0 || (c == 0 && !hiOpen)) hiNum = num, hiDen = den, hiOpen = true;
    }
  }
  const int64_t c = loNum * hiDen - hiNum * loDen;
  return c < 0 || (c == 0 && !loOpen && !hiOpen);
}

TEST(SegmentTriangleContact, MatchesExactClippingOnAGrid) {
  // Small integer coordinates: shared endpoints, collinear vertices, segments
  // along edges and zero-area triangles all occur many times.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coord(0, 3);
  int interior = 0, edges = 0, none = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    int64_t p[5][2];
    for (auto& q : p) q[0] = coord(rng), q[1] = coord(rng);
    const Vec2 v[5] = {{double(p[0][0]), double(p[0][1])}, {double(p[1][0]), double(p[1][1])},
                       {double(p[2][0]), double(p[2][1])}, {double(p[3][0]), double(p[3][1])},
                       {double(p[4][0]), double(p[4][1])}};
    const int sign = orientation2D(v[0], v[1], v[2]);
    const uint8_t bits = segmentTriangleContact(v[3], v[4], v, sign);
    const bool expectInterior = segmentMeetsOpenInteriorReference(p[3], p[4], p);
    ASSERT_EQ((bits & kContactInterior) != 0, expectInterior) << "trial " << trial;
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ((bits & (kContactEdge0 << k)) != 0, segmentsIntersect2D(v[k], v[(k + 1) % 3], v[3], v[4]))
          << "trial " << trial << " edge " << k;
    interior += expectInterior;
    edges += (bits & ~kContactInterior) != 0;
    none += bits == 0;
  }
  // Every kind of answer occurred, so the comparison means something.
  EXPECT_GT(interior, 10000);
  EXPECT_GT(edges, 10000);
  EXPECT_GT(none, 10000);
}

// Random triangle soups: the grid broad phase must equal brute force.
struct Soup {
  std::vector<Vec2> points;
  std::vector<Face> tris;
};

Soup randomSoup(int n, double size, unsigned seed, bool snap) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0, 10), off(-size, size);
  Soup s;
  for (int i = 0; i < n; ++i) {
    const Vec2 c(pos(rng), pos(rng));
    for (int k = 0; k < 3; ++k) {
      Vec2 p = c + Vec2(off(rng), off(rng));
      if (snap) p = (p * 4).array().round() / 4;  // many exact coincidences and collinearities
      s.points.push_back(p);
    }
    s.tris.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  }
  // A few huge triangles covering everything.
  s.points.insert(s.points.end(), {{-100, -100}, {100, -90}, {0, 100}});
  s.tris.push_back({3 * n, 3 * n + 1, 3 * n + 2});
  return s;
}

TEST(FindOverlappingTriangles, MatchesBruteForce) {
  for (bool snap : {false, true})
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const Soup s = randomSoup(600, snap ? 0.6 : 0.3, seed, snap);
      std::vector<std::pair<int, int>> brute;
      for (int i = 0; i < int(s.tris.size()); ++i)
        for (int j = i + 1; j < int(s.tris.size()); ++j) {
          const Face &a = s.tris[i], &b = s.tris[j];
          if (trianglesOverlap2D(s.points[a[0]], s.points[a[1]], s.points[a[2]], s.points[b[0]], s.points[b[1]],
                                 s.points[b[2]]))
            brute.emplace_back(i, j);
        }
      const auto grid = findOverlappingTriangles(s.points, s.tris);
      EXPECT_EQ(grid, brute) << "seed " << seed << " snap " << snap;
      EXPECT_GT(brute.size(), 600u);  // every triangle overlaps the huge one

      // trianglesOverlappingAny / markOverlappingTriangles against the same answer.
      const std::vector<Face> query(s.tris.begin(), s.tris.begin() + 300),
          against(s.tris.begin() + 300, s.tris.end());
      std::vector<int> expectAny;
      std::vector<char> expectQ(query.size(), 0), expectA(against.size(), 0);
      for (const auto& [i, j] : brute) {
        if (i < 300 && j >= 300) expectQ[i] = expectA[j - 300] = 1;
        if (i >= 300) expectA[i - 300] = expectA[j - 300] = 1;
      }
      for (int i = 0; i < 300; ++i)
        if (expectQ[i]) expectAny.push_back(i);
      EXPECT_EQ(trianglesOverlappingAny(s.points, query, against), expectAny);
      OverlapScratch scratch;
      std::vector<char> hitQ, hitA;
      markOverlappingTriangles(s.points, query, against, true, scratch, hitQ, hitA);
      EXPECT_EQ(hitQ, expectQ);
      EXPECT_EQ(hitA, expectA);
    }
}

TEST(FindOverlappingTriangles, LargeParallelPathMatchesSequential) {
  const Soup s = randomSoup(30000, 0.05, 7, false);
  OverlapScratch scratch;
  std::vector<std::pair<int, int>> sequential;
  findOverlappingTriangles(s.points, s.tris, scratch, sequential);
  EXPECT_EQ(findOverlappingTriangles(s.points, s.tris), sequential);
  EXPECT_GT(sequential.size(), 30000u);
}

TEST(FindOverlappingTriangles, EdgeCases) {
  EXPECT_TRUE(findOverlappingTriangles({}, {}).empty());
  // All points equal: degenerate triangles, no pairs, no crash.
  const std::vector<Vec2> same(9, Vec2(1, 1));
  EXPECT_TRUE(findOverlappingTriangles(same, {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}}).empty());
  // A regular grid mesh (neighbours share edges and vertices): no overlaps.
  std::vector<Vec2> pts;
  std::vector<Face> tris;
  const int n = 60;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) pts.emplace_back(x * 0.1, y * 0.1);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int a = y * (n + 1) + x, b = a + 1, c = a + n + 2, d = a + n + 1;
      tris.push_back({a, b, c});
      tris.push_back({a, c, d});
    }
  EXPECT_TRUE(findOverlappingTriangles(pts, tris).empty());
  // Fold one triangle onto its neighbour: exactly that pair overlaps.
  tris.push_back({0, 1, n + 2});
  const auto pairs = findOverlappingTriangles(pts, tris);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], std::make_pair(0, int(tris.size()) - 1));
}

TEST(FindIntersectingSegments, PolygonsAndBruteForce) {
  // A square: simple.
  const std::vector<Vec2> sq = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_TRUE(findIntersectingSegments(sq, {{0, 1}, {1, 2}, {2, 3}, {3, 0}}).empty());
  // A bow tie (0,0)-(1,0)-(0,1)-(1,1): its two diagonal edges 1 and 3 cross.
  const auto bow = findIntersectingSegments(sq, {{0, 1}, {1, 3}, {3, 2}, {2, 0}});
  ASSERT_EQ(bow.size(), 1u);
  EXPECT_EQ(bow[0], std::make_pair(1, 3));

  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(0, 10), off(-0.5, 0.5);
  std::vector<Vec2> pts;
  std::vector<std::array<int, 2>> segs;
  for (int i = 0; i < 800; ++i) {
    const Vec2 c(pos(rng), pos(rng));
    pts.push_back(((c + Vec2(off(rng), off(rng))) * 2).array().round() / 2);
    pts.push_back(((c + Vec2(off(rng), off(rng))) * 2).array().round() / 2);
    segs.push_back({2 * i, 2 * i + 1});
  }
  std::vector<std::pair<int, int>> brute;
  for (int i = 0; i < int(segs.size()); ++i)
    for (int j = i + 1; j < int(segs.size()); ++j)
      if (segmentsIntersect2D(pts[segs[i][0]], pts[segs[i][1]], pts[segs[j][0]], pts[segs[j][1]]))
        brute.emplace_back(i, j);
  EXPECT_EQ(findIntersectingSegments(pts, segs), brute);
  EXPECT_GT(brute.size(), 100u);
}

}  // namespace
}  // namespace parting
