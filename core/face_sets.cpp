// Candidate face sets (Sec 4, 4.1). Per direction the work is linear in the
// face count, whatever the number of front components k:
//  1. one union-find sweep in face order labels the edge-connected components
//     of front faces (d.n >= 0) and of back faces together: the "nodes";
//  2. nodes touching across a mesh edge form a small bipartite node graph;
//  3. the complement F \ L_j of set j is that graph without node j, so its
//     components are what removing j leaves: one DFS with low-links
//     (articulation points) gives, for every j at once, the separated child
//     subtrees (contiguous ranges of the DFS preorder) and the "rest";
//  4. components with projected area < gamma are absorbed (Sec 4.1), and one
//     ascending scan over the faces writes every set's sorted face list.
#include "core/face_sets.h"

#include "core/directions.h"

#include <CGAL/MP_Float.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

namespace parting {

namespace {

constexpr double kUnitRoundoff = 1.1102230246251565e-16;  // 2^-53
// d.((b-a)x(c-a)) in doubles: two rounded differences, a cross product and a
// dot product stay within 7 eps times the permanent (cf. Shewchuk's orient3d
// bound); 9 leaves room for the second-order terms and |d_i| slightly above 1.
constexpr double kFilterFactor = 9.0 * kUnitRoundoff;
// Below this the relative bound could be spoiled by underflow: go exact.
constexpr double kTinyPermanent = 1e-280;

// Sum over i of |d_i| (|e1_j e2_k| + |e1_k e2_j|), (i, j, k) cyclic.
double permanent(const Vec3& e1, const Vec3& e2, const Vec3& absD) {
  return absD.x() * (std::abs(e1.y() * e2.z()) + std::abs(e1.z() * e2.y())) +
         absD.y() * (std::abs(e1.z() * e2.x()) + std::abs(e1.x() * e2.z())) +
         absD.z() * (std::abs(e1.x() * e2.y()) + std::abs(e1.y() * e2.x()));
}

int exactOrientationSign(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  using Q = CGAL::MP_Float;
  const Q e1x = Q(b.x()) - Q(a.x()), e1y = Q(b.y()) - Q(a.y()), e1z = Q(b.z()) - Q(a.z());
  const Q e2x = Q(c.x()) - Q(a.x()), e2y = Q(c.y()) - Q(a.y()), e2z = Q(c.z()) - Q(a.z());
  const Q s = Q(d.x()) * (e1y * e2z - e1z * e2y) + Q(d.y()) * (e1z * e2x - e1x * e2z) +
              Q(d.z()) * (e1x * e2y - e1y * e2x);
  return static_cast<int>(s.sign());
}

}  // namespace

bool satisfiesC1(const TriMesh& mesh, int f, const Vec3& d) {
  const Face& t = mesh.F[f];
  const Vec3& a = mesh.V[t[0]];
  const Vec3& b = mesh.V[t[1]];
  const Vec3& c = mesh.V[t[2]];
  const Vec3 e1 = b - a, e2 = c - a;
  const double s = d.dot(e1.cross(e2));
  const double perm = permanent(e1, e2, d.cwiseAbs());
  if (perm > kTinyPermanent) {
    const double bound = kFilterFactor * perm;
    if (s > bound) return true;
    if (s < -bound) return false;
  }
  return exactOrientationSign(a, b, c, d) >= 0;
}

int FrontFaceTest::exactSign(int f, const Vec3& d) const {
  const Face& t = mesh_->F[f];
  return exactOrientationSign(mesh_->V[t[0]], mesh_->V[t[1]], mesh_->V[t[2]], d);
}

FrontFaceTest::FrontFaceTest(const TriMesh& mesh) : mesh_(&mesh) {
  const int nf = mesh.numFaces();
  areaVector_.resize(nf);
  bound_.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const Face& t = mesh.F[f];
    const Vec3 e1 = mesh.V[t[1]] - mesh.V[t[0]], e2 = mesh.V[t[2]] - mesh.V[t[0]];
    areaVector_[f] = e1.cross(e2);
    const double perm = permanent(e1, e2, Vec3::Ones());
    // An infinite bound sends the face to the exact test for every direction.
    bound_[f] = perm > kTinyPermanent ? kFilterFactor * perm : std::numeric_limits<double>::infinity();
  }
}

namespace {

// Per-thread buffers, reused across directions: nothing is allocated per face.
struct Scratch {
  // per face
  std::vector<uint8_t> front;
  std::vector<int> node;     // component ("node") id of the face (union-find parent while labelling)
  std::vector<double> proj;  // signed projected area A_f (n_f . d)
  std::vector<int> stack;
  // per node
  std::vector<uint8_t> nodeFront;
  std::vector<double> weight;     // unsigned projected area sum A_f |n_f.d| (Sec 4.1)
  std::vector<double> area;       // surface area
  std::vector<double> scoreArea;  // the same, summed face by face in face order (see labelNodes)
  std::vector<int> faceCount;
  std::vector<double> minDot;     // smallest d.n over the node's faces (front nodes)
  std::vector<double> maxDot;     // largest d.n over the node's faces (minus -d's smallest: setsForOpposite)
  std::vector<int> setOf;         // front node -> set index within the direction, else -1
  // node graph (CSR)
  std::vector<std::array<int, 2>> crossings;
  std::vector<int> adjStart, adj;
  // DFS
  std::vector<int> disc, low, parent, subSize, order, rootOf, cursor;
  std::vector<double> subWeight;
  std::vector<uint8_t> separated;  // low[v] >= disc[parent[v]]: removing the parent cuts v's subtree off
  // absorption
  struct Block {
    int set, begin, end;  // preorder range [begin, end) absorbed into `set`
  };
  std::vector<Block> blocks;
  std::vector<int> absorberStart, absorbers;
};

struct SetMeta {
  double flippedWeight = 0.0;  // projected area of the absorbed back faces (Sec 6.5 estimate)
  double minDot = 0.0;         // smallest d.n over the set's own front faces
};

struct DirectionSets {
  std::vector<CandidateSet> sets;
  std::vector<SetMeta> meta;
  double largestFront = 0.0;  // area of the largest front component (Sec 4.3's score)
};

int addNode(Scratch& s, bool front) {
  s.nodeFront.push_back(front);
  s.weight.push_back(0.0);
  s.area.push_back(0.0);
  s.scoreArea.push_back(0.0);
  s.faceCount.push_back(0);
  s.minDot.push_back(std::numeric_limits<double>::infinity());
  s.maxDot.push_back(-std::numeric_limits<double>::infinity());
  return static_cast<int>(s.nodeFront.size()) - 1;
}

int findRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];  // path halving
  return x;
}

// Step 0: (C1) per face, exactly. Returns true if some face is tangent to d
// (exact sign 0): it faces both d and -d, so -d's front faces are not d's
// back faces (setsForOpposite does not apply).
bool classifyFaces(const FrontFaceTest& test, const Vec3& d, Scratch& s) {
  const int nf = static_cast<int>(s.front.size());
  bool tangent = false;
  for (int f = 0; f < nf; ++f) {
    const int sign = test.sign(f, d);
    tangent |= sign == 0;
    s.front[f] = sign >= 0;
    s.proj[f] = 0.5 * d.dot(test.areaVector(f));  // A_f (n_f . d)
  }
  return tangent;
}

// Step 1: components of front faces and of back faces together, by union-find
// over the edges in index order (sequential memory access; a BFS over 400k
// faces spends its time in cache misses). Linking to the smaller root keeps
// each root the smallest face of its component, so node ids follow smallest
// faces. Edges between a front and a back face are kept for step 2.
void labelNodes(const MeshTopology& topo, const std::vector<double>& areas, Scratch& s) {
  const int nf = static_cast<int>(areas.size());
  for (int f = 0; f < nf; ++f) s.node[f] = f;  // union-find parent
  s.crossings.clear();
  for (int f = 0; f < nf; ++f) {
    int root = f;  // f is still a singleton: only faces after it link to it
    for (int g : topo.faceNeighbors[f]) {
      if (g < 0 || g > f) continue;  // each interior edge once, from its larger face
      if (s.front[g] != s.front[f]) {
        s.crossings.push_back({g, f});
        continue;
      }
      const int r = findRoot(s.node, g);
      if (r == root) continue;
      const int lo = std::min(r, root), hi = std::max(r, root);
      s.node[hi] = lo;
      root = lo;
    }
    s.node[f] = root;  // keeps later finds through f short
  }
  s.nodeFront.clear(), s.weight.clear(), s.area.clear(), s.faceCount.clear(), s.minDot.clear(), s.maxDot.clear();
  s.scoreArea.clear();
  for (int f = 0; f < nf; ++f) s.node[f] = findRoot(s.node, f);
  // Now node[f] is f's root r <= f; a root's entry is replaced by its node id
  // when the scan reaches it, before any later face of its component reads it.
  // Node sums are accumulated over runs of consecutive faces of one node (the
  // common case), which keeps the loop out of store-to-load chains.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int cur = -1, count = 0;
  double weight = 0.0, area = 0.0, minDot = kInf, maxDot = -kInf;
  auto flush = [&] {
    if (cur < 0) return;
    s.weight[cur] += weight, s.area[cur] += area, s.faceCount[cur] += count;
    s.minDot[cur] = std::min(s.minDot[cur], minDot);
    s.maxDot[cur] = std::max(s.maxDot[cur], maxDot);
    weight = area = 0.0, count = 0, minDot = kInf, maxDot = -kInf;
  };
  for (int f = 0; f < nf; ++f) {
    const int r = s.node[f];
    const int v = r == f ? addNode(s, s.front[f]) : s.node[r];
    s.node[f] = v;
    if (v != cur) flush(), cur = v;
    weight += std::abs(s.proj[f]);
    area += areas[f];
    // Sec 4.3's score compares these areas between directions, and on a
    // symmetric mesh nearly equal ones decide which direction is a local
    // maximum: summed face by face like largestFrontComponentArea (the runs
    // above round differently), the refined directions are the same.
    s.scoreArea[v] += areas[f];
    ++count;
    if (areas[f] > 0.0) {  // a node's faces all face one way: its d.n range serves d and -d
      minDot = std::min(minDot, s.proj[f] / areas[f]);
      maxDot = std::max(maxDot, s.proj[f] / areas[f]);
    }
  }
  flush();
}

// Step 2: node adjacency in CSR form. Parallel edges are kept: they do not
// change which nodes are articulation points.
void buildNodeGraph(Scratch& s) {
  const int nodes = static_cast<int>(s.nodeFront.size());
  for (auto& c : s.crossings) c = {s.node[c[0]], s.node[c[1]]};
  s.adjStart.assign(nodes + 1, 0);
  for (const auto& c : s.crossings) ++s.adjStart[c[0] + 1], ++s.adjStart[c[1] + 1];
  for (int v = 0; v < nodes; ++v) s.adjStart[v + 1] += s.adjStart[v];
  s.adj.resize(s.adjStart[nodes]);
  s.cursor.assign(s.adjStart.begin(), s.adjStart.end() - 1);
  for (const auto& c : s.crossings) {
    s.adj[s.cursor[c[0]]++] = c[1];
    s.adj[s.cursor[c[1]]++] = c[0];
  }
}

// Step 3: iterative DFS with low-links over every connected part of the node graph.
void articulationDfs(Scratch& s) {
  const int nodes = static_cast<int>(s.nodeFront.size());
  s.disc.assign(nodes, -1);
  s.low.resize(nodes), s.parent.assign(nodes, -1), s.subSize.assign(nodes, 1), s.order.resize(nodes);
  s.rootOf.resize(nodes), s.subWeight.assign(s.weight.begin(), s.weight.end()), s.separated.assign(nodes, 0);
  s.cursor.assign(s.adjStart.begin(), s.adjStart.end() - 1);
  int time = 0;
  for (int root = 0; root < nodes; ++root) {
    if (s.disc[root] >= 0) continue;
    s.disc[root] = s.low[root] = time;
    s.order[time++] = root;
    s.rootOf[root] = root;
    s.stack.push_back(root);
    while (!s.stack.empty()) {
      const int v = s.stack.back();
      if (s.cursor[v] < s.adjStart[v + 1]) {
        const int w = s.adj[s.cursor[v]++];
        if (s.disc[w] < 0) {
          s.disc[w] = s.low[w] = time;
          s.order[time++] = w;
          s.parent[w] = v;
          s.rootOf[w] = root;
          s.stack.push_back(w);
        } else {
          s.low[v] = std::min(s.low[v], s.disc[w]);
        }
        continue;
      }
      s.stack.pop_back();
      const int p = s.parent[v];
      if (p < 0) continue;
      s.low[p] = std::min(s.low[p], s.low[v]);
      s.subWeight[p] += s.subWeight[v];
      s.subSize[p] += s.subSize[v];
      s.separated[v] = s.low[v] >= s.disc[p];
    }
  }
}

// Step 4a: the complement components of every set j (Sec 4.1) and which of
// them are absorbed. Removing j leaves each separated child subtree on its own
// and joins everything else of j's connected part (ancestors, the other
// children) into one "rest" component. Children of j are the consecutive
// subtrees following j in preorder.
void collectAbsorbedBlocks(double gamma, Scratch& s) {
  const int nodes = static_cast<int>(s.nodeFront.size());
  s.blocks.clear();
  for (int j = 0; j < nodes; ++j) {
    if (!s.nodeFront[j]) continue;
    const int set = s.setOf[j];
    const int begin = s.disc[j], end = begin + s.subSize[j];
    const int root = s.rootOf[j];
    double cut = s.weight[j];  // j and its separated subtrees
    for (int q = begin + 1; q < end; q += s.subSize[s.order[q]]) {
      const int c = s.order[q];
      if (!s.separated[c]) continue;
      cut += s.subWeight[c];
      if (s.subWeight[c] < gamma) s.blocks.push_back({set, q, q + s.subSize[c]});
    }
    if (root == j) continue;  // the root's children are all separated: no rest
    const double rest = s.subWeight[root] - cut;
    if (rest >= gamma) continue;
    const int rootBegin = s.disc[root], rootEnd = rootBegin + s.subSize[root];
    s.blocks.push_back({set, rootBegin, begin});
    for (int q = begin + 1; q < end; q += s.subSize[s.order[q]])
      if (!s.separated[s.order[q]]) s.blocks.push_back({set, q, q + s.subSize[s.order[q]]});
    if (end < rootEnd) s.blocks.push_back({set, end, rootEnd});
  }
}

// Step 4b: per node, the sets that absorb it (CSR, sets ascending per node).
void buildAbsorberLists(Scratch& s) {
  const int nodes = static_cast<int>(s.nodeFront.size());
  s.absorberStart.assign(nodes + 1, 0);
  for (const auto& b : s.blocks)
    for (int q = b.begin; q < b.end; ++q) ++s.absorberStart[s.order[q] + 1];
  for (int v = 0; v < nodes; ++v) s.absorberStart[v + 1] += s.absorberStart[v];
  s.absorbers.resize(s.absorberStart[nodes]);
  s.cursor.assign(s.absorberStart.begin(), s.absorberStart.end() - 1);
  for (const auto& b : s.blocks)
    for (int q = b.begin; q < b.end; ++q) s.absorbers[s.cursor[s.order[q]]++] = b.set;
}

// Step 4c: sizes, areas and metadata per set, then one ascending scan over the
// faces so every face list comes out sorted without a sort.
DirectionSets emitSets(const Vec3& d, Scratch& s) {
  const int nodes = static_cast<int>(s.nodeFront.size());
  DirectionSets out;
  std::vector<int> owner;  // set index -> its front node
  for (int v = 0; v < nodes; ++v)
    if (s.nodeFront[v]) owner.push_back(v);
  const int numSets = static_cast<int>(owner.size());
  out.sets.resize(numSets);
  out.meta.resize(numSets);
  std::vector<int> size(numSets);
  for (int i = 0; i < numSets; ++i) {
    const int v = owner[i];
    size[i] = s.faceCount[v];
    out.sets[i].direction = d;
    out.sets[i].area = s.area[v];
    out.meta[i].minDot = s.minDot[v];
    out.largestFront = std::max(out.largestFront, s.scoreArea[v]);
  }
  for (int v = 0; v < nodes; ++v)
    for (int k = s.absorberStart[v]; k < s.absorberStart[v + 1]; ++k) {
      const int i = s.absorbers[k];
      size[i] += s.faceCount[v];
      out.sets[i].area += s.area[v];
      if (!s.nodeFront[v]) out.meta[i].flippedWeight += s.weight[v];
    }
  for (int i = 0; i < numSets; ++i) {
    out.sets[i].faces.resize(size[i]);
    out.sets[i].flags.resize(size[i]);
    size[i] = 0;  // reused as the write cursor
  }
  const int nf = static_cast<int>(s.node.size());
  for (int f = 0; f < nf; ++f) {
    const int v = s.node[f];
    if (s.nodeFront[v]) {
      const int i = s.setOf[v];
      out.sets[i].faces[size[i]] = f;
      out.sets[i].flags[size[i]++] = 0;
    }
    // Absorbed faces facing away violate (C1); absorbed front faces of another
    // component of this direction do not.
    const uint8_t flag = s.front[f] ? 0 : kFlipped;
    for (int k = s.absorberStart[v]; k < s.absorberStart[v + 1]; ++k) {
      const int i = s.absorbers[k];
      out.sets[i].faces[size[i]] = f;
      out.sets[i].flags[size[i]++] = flag;
    }
  }
  return out;
}

// Steps 4a-c on the node graph in `s`: every front node is a set.
DirectionSets setsOfNodes(const Vec3& d, double gamma, Scratch& s) {
  const int nodes = static_cast<int>(s.nodeFront.size());
  s.setOf.assign(nodes, -1);
  for (int v = 0, next = 0; v < nodes; ++v)
    if (s.nodeFront[v]) s.setOf[v] = next++;
  collectAbsorbedBlocks(gamma, s);
  buildAbsorberLists(s);
  return emitSets(d, s);
}

// Sets for d; *tangent: see classifyFaces.
DirectionSets setsForDirection(const MeshTopology& topo, const FrontFaceTest& test, const std::vector<double>& areas,
                               const Vec3& d, double gamma, Scratch& s, bool* tangent) {
  *tangent = classifyFaces(test, d, s);
  labelNodes(topo, areas, s);
  buildNodeGraph(s);
  articulationDfs(s);
  return setsOfNodes(d, gamma, s);
}

// Sets for -d right after setsForDirection(d) found no tangent face. Then -d's
// front faces are exactly d's back faces, so its components (nodes), node
// graph, projected weights |n.d| and DFS are d's: only which nodes face front
// changes. Sampled directions come in antipodal pairs (sampleSymmetricDirections),
// so this halves steps 0-3.
DirectionSets setsForOpposite(const Vec3& minusD, double gamma, Scratch& s) {
  for (uint8_t& front : s.front) front = !front;
  for (size_t v = 0; v < s.nodeFront.size(); ++v) {
    s.nodeFront[v] = !s.nodeFront[v];
    const double minDot = s.minDot[v];
    s.minDot[v] = -s.maxDot[v];
    s.maxDot[v] = -minDot;
  }
  return setsOfNodes(minusD, gamma, s);
}


uint64_t hashFaces(const std::vector<int>& faces) {
  uint64_t h = 0x9e3779b97f4a7c15ull ^ faces.size();
  for (int f : faces) {
    h ^= static_cast<uint64_t>(static_cast<uint32_t>(f)) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    h *= 0xff51afd7ed558ccdull;
  }
  return h;
}

// Which of two identical face lists to keep: the smaller a-priori deformation
// (projected area of flipped faces, Sec 6.5), then the direction that fits the
// set's own faces best (largest smallest d.n), then the earlier set.
bool betterFit(const SetMeta& a, int ia, const SetMeta& b, int ib) {
  if (a.flippedWeight != b.flippedWeight) return a.flippedWeight < b.flippedWeight;
  if (a.minDot != b.minDot) return a.minDot > b.minDot;
  return ia < ib;
}

// Keeps one set per distinct face list; the survivors stay in their original
// order, so the result depends only on the input, not on scheduling.
std::vector<char> deduplicate(const std::vector<CandidateSet>& sets, const std::vector<SetMeta>& meta) {
  const int n = static_cast<int>(sets.size());
  std::vector<uint64_t> hash(n);
  tbb::parallel_for(0, n, [&](int i) { hash[i] = hashFaces(sets[i].faces); });
  std::vector<int> byHash(n);
  std::iota(byHash.begin(), byHash.end(), 0);
  std::sort(byHash.begin(), byHash.end(), [&](int a, int b) { return hash[a] != hash[b] ? hash[a] < hash[b] : a < b; });
  std::vector<char> keep(n, 1);
  std::vector<int> classes;  // current best member of each distinct list in the hash group
  for (int g = 0; g < n;) {
    int h = g;
    while (h < n && hash[byHash[h]] == hash[byHash[g]]) ++h;
    classes.clear();
    for (int k = g; k < h; ++k) {
      const int i = byHash[k];
      auto same = std::find_if(classes.begin(), classes.end(), [&](int c) { return sets[c].faces == sets[i].faces; });
      if (same == classes.end()) {
        classes.push_back(i);
      } else if (betterFit(meta[i], i, meta[*same], *same)) {
        keep[*same] = 0;
        *same = i;
      } else {
        keep[i] = 0;
      }
    }
    g = h;
  }
  return keep;
}

}  // namespace

struct CandidateSetBuilder::Impl {
  Impl(const TriMesh& mesh, const MeshTopology& topo, const FaceSetOptions& options)
      : topo(topo), options(options), test(mesh), areas(faceAreas(mesh)), scratch([nf = mesh.numFaces()] {
          Scratch s;
          s.front.resize(nf);
          s.node.resize(nf);
          s.proj.resize(nf);
          return s;
        }) {}

  const MeshTopology& topo;
  const FaceSetOptions options;
  const FrontFaceTest test;
  const std::vector<double> areas;
  tbb::enumerable_thread_specific<Scratch> scratch;
  std::vector<DirectionSets> perDirection;
};

CandidateSetBuilder::CandidateSetBuilder(const TriMesh& mesh, const MeshTopology& topo, const FaceSetOptions& options)
    : impl_(std::make_unique<Impl>(mesh, topo, options)) {}

CandidateSetBuilder::~CandidateSetBuilder() = default;

std::vector<double> CandidateSetBuilder::add(const std::vector<Vec3>& directions, const Progress& progress) {
  Impl& m = *impl_;
  const size_t first = m.perDirection.size();
  m.perDirection.resize(first + directions.size());
  DirectionSets* out = m.perDirection.data() + first;
  // The exact front test's bound assumes |d_i| <= 1: use the unit directions.
  std::vector<Vec3> unit(directions.size());
  for (size_t i = 0; i < directions.size(); ++i) unit[i] = directions[i].normalized();
  const std::vector<int> opposite =
      m.options.shareOpposite ? oppositeDirections(unit) : std::vector<int>(unit.size(), -1);
  const std::vector<int> jobs = firstOfEachPair(opposite);  // a direction, and its opposite with it
  std::atomic<int> done{0};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, jobs.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    Scratch& s = m.scratch.local();
    for (size_t k = r.begin(); k != r.end(); ++k) {
      progress.checkCancel();
      const int i = jobs[k], j = opposite[i];
      bool tangent = false;
      out[i] = setsForDirection(m.topo, m.test, m.areas, unit[i], m.options.gamma, s, &tangent);
      if (j >= 0) {
        out[j] = tangent ? setsForDirection(m.topo, m.test, m.areas, unit[j], m.options.gamma, s, &tangent)
                         : setsForOpposite(unit[j], m.options.gamma, s);
      }
      const int finished = done += j >= 0 ? 2 : 1;
      progress.report("candidate sets", double(finished) / directions.size());
    }
  });
  progress.checkCancel();
  std::vector<double> score(directions.size());
  for (size_t i = 0; i < directions.size(); ++i) score[i] = out[i].largestFront;
  return score;
}

std::vector<CandidateSet> CandidateSetBuilder::finish() {
  std::vector<DirectionSets> perDirection = std::move(impl_->perDirection);
  impl_->perDirection.clear();
  std::vector<CandidateSet> sets;
  std::vector<SetMeta> meta;
  for (DirectionSets& ds : perDirection) {
    for (CandidateSet& set : ds.sets) sets.push_back(std::move(set));
    meta.insert(meta.end(), ds.meta.begin(), ds.meta.end());
    ds = DirectionSets();  // release as we go: the sets are the bulk of the memory
  }
  if (!impl_->options.deduplicate) return sets;
  const std::vector<char> keep = deduplicate(sets, meta);
  std::vector<CandidateSet> unique;
  unique.reserve(std::count(keep.begin(), keep.end(), 1));
  for (size_t i = 0; i < sets.size(); ++i)
    if (keep[i]) unique.push_back(std::move(sets[i]));
  return unique;
}

std::vector<CandidateSet> buildCandidateSets(const TriMesh& mesh, const MeshTopology& topo,
                                             const std::vector<Vec3>& directions, const FaceSetOptions& options,
                                             const Progress& progress) {
  CandidateSetBuilder builder(mesh, topo, options);
  builder.add(directions, progress);
  return builder.finish();
}

}  // namespace parting
