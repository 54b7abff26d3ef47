// Alpha-expansion with label costs (Sec 5.2; Boykov et al. 2001, Delong et al.
// 2012) on the compact LabelingModel (core/mrf_io.h). The solver never builds
// an index face -> labels: a face's flag under its current label is cached and
// updated when the face switches.
//
// Speed (the paper's gco run takes minutes): an expansion is skipped when it
// provably cannot lower the energy, either because nothing near L_alpha changed
// since alpha last failed, or because an upper bound on its gain is <= 0. The
// first tests work on blocks of ~256 edge-connected faces, so they cost
// O(#blocks of L_alpha); the exact bound then costs one pass over L_alpha. A
// skipped expansion would have been rejected, so skipping never changes the
// result.
//
// Submodularity (Eq. 8) of every expansion with "infinite" = K: for a seam
// edge p-q with current labels b = l_p, c = l_q (b, c != alpha) the move costs
// are A = V(b, c), B = V(b, alpha), C = V(alpha, c), D = V(alpha, alpha) = 0 and
// we need B + C >= A + D. If b == c, A = 0. Otherwise A is len or K. Each cause
// of a K in A is also a cause in B or C: "p no-seam under b" and "d_b . t_q < 0"
// are causes of B (p keeps b there, q's neighbour label is b), "q no-seam under
// c" and "d_c . t_p < 0" are causes of C. So A = K implies B + C >= K, and
// A = len implies B >= len (b != alpha, so B is len or K). K is larger than any
// change of the finite part the move can make (see fineGain), so the cut
// minimizes the hard count first, as Energy::operator< does. Hard terms are
// counted exactly outside the cut (Energy::hard).
#include "core/alpha_expansion.h"

#include "core/errors.h"
#include "core/mrf_io.h"

#include <maxflow/graph.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <deque>
#include <limits>
#include <cmath>
#include <atomic>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

namespace parting {

namespace {

using FlowGraph = maxflow::Graph<double, double, double>;
using ModelLabel = LabelingModel::Label;

void throwGraphError(const char* message) { throw std::runtime_error(std::string("max-flow: ") + message); }

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Fisher-Yates with our own generator: std::shuffle's results differ between
/// standard libraries, and "same seed, same labels" must hold everywhere.
std::vector<int> randomPermutation(int n, uint64_t seed) {
  std::vector<int> p(n);
  for (int i = 0; i < n; ++i) p[i] = i;
  uint64_t state = splitmix64(seed);
  for (int i = n - 1; i > 0; --i) {
    state = splitmix64(state);
    const int j = static_cast<int>((static_cast<unsigned __int128>(state) * (i + 1)) >> 64);
    std::swap(p[i], p[j]);
  }
  return p;
}

/// Index of face f among label L's entries, or -1.
int entryOf(const ModelLabel& L, int f) {
  const int* it = std::lower_bound(L.faces, L.faces + L.size, f);
  return it != L.faces + L.size && *it == f ? static_cast<int>(it - L.faces) : -1;
}

bool isSubset(const uint64_t* a, const uint64_t* b, int words) {
  for (int w = 0; w < words; ++w)
    if (a[w] & ~b[w]) return false;
  return true;
}

}  // namespace

std::vector<SeamEdge> seamEdges(const TriMesh& mesh, const MeshTopology& topology) {
  std::vector<int> interior;
  interior.reserve(topology.numEdges());
  for (int e = 0; e < topology.numEdges(); ++e)
    if (!topology.isBoundaryEdge(e)) interior.push_back(e);
  // Eq. 2 for the edge as it runs in face f, a -> b: t = n_f x (v_a - v_b).
  const auto tangent = [&](int f, int e) -> Vec3 {
    for (int k = 0; k < 3; ++k)
      if (topology.faceEdges[f][k] == e) {
        const Vec3 t = faceNormal(mesh, f).cross(mesh.V[mesh.F[f][k]] - mesh.V[mesh.F[f][(k + 1) % 3]]);
        const double n = t.norm();
        return n > 0.0 ? Vec3(t / n) : Vec3::Zero();
      }
    return Vec3::Zero();
  };
  std::vector<SeamEdge> out(interior.size());
  tbb::parallel_for(size_t(0), interior.size(), [&](size_t i) {
    const int e = interior[i];
    SeamEdge& s = out[i];
    s.f = topology.edgeFaces[e][0];
    s.g = topology.edgeFaces[e][1];
    const Vec3 edge = mesh.V[topology.edgeVertices[e][0]] - mesh.V[topology.edgeVertices[e][1]];
    s.length = edge.norm();
    if (s.length > 0.0) s.along = edge / s.length;
    s.tf = tangent(s.f, e);
    s.tg = tangent(s.g, e);
  });
  return out;
}

struct AlphaExpansionSolver::Impl {
  std::shared_ptr<const LabelingModel> model;
  SegmentationProblem problem;  // current constraints and lambda
  AlphaExpansionOptions options;
  std::vector<uint8_t> mask;    // FaceMaskBit per face
  double eps = 0.0;             // finite energy changes below this are round-off
  bool initialized = false;

  // The labeling and what is cached about it.
  std::vector<int> labels;
  std::vector<uint8_t> noSeam;                    // per face: s(f, l_f) of Eq. 7
  std::vector<int> count, used, usedPos;          // faces per label; labels in use; position in `used`
  std::vector<std::vector<int>> blockCount;       // per label, allocated on first use: its faces per block
  std::vector<std::vector<uint64_t>> blockBits;   // per label: the blocks where blockCount > 0
  std::vector<int64_t> blockHard;                 // per block: hard edges with a face in it
  std::vector<double> blockSeam;                  // per block: seam length on edges with a face in it
  Energy energy;

  // Change tracking. A block is stamped with the step in which a face in it or
  // next to it switched; a label remembers the step it was last tried in and
  // the step in which it last lost faces.
  int64_t stepIndex = 0, sinceImprovement = 0;
  std::vector<int64_t> blockStamp, lastTried, dropStamp;
  std::vector<int> order;
  int pos = 0;
  std::vector<char> disabled;  // per label: kept out of expansions during a label-removal trial
  ExpansionStats stats;

  // Moves an edit queues ahead of the cycle (setConstraints, setLambda): local
  // ones, whose variables are only the faces in `window`, the last constraint
  // edit's neighbourhood; or full expansions of the labels in use.
  struct QueuedMove {
    int label = -1;
    bool local = false;
  };
  std::vector<QueuedMove> queued;
  size_t queuedPos = 0;
  int localPasses = 0;           // passes over the local moves so far
  bool queuedImproved = false;   // some move of the current pass improved
  std::vector<char> window;      // per face, for local moves
  std::vector<int> windowFaces;  // the faces with window[f] set
  static constexpr int kLocalPasses = 3;

  // Expansion scratch, reused by every expansion; spare ones hold the
  // expansions solved ahead on a second core (runExpansion).
  struct Work {
    std::unique_ptr<FlowGraph> graph;
    std::vector<int> nodeOf, nodeFace, varCount, auxOf, switched, forcedHard, touched;
    std::vector<uint8_t> nodeNoSeam;
    std::vector<char> x, mustKeep;
    std::vector<int> pinStack;
    std::vector<int> seen, candidateLabels, candidateVars, candidateStart, candidateFill;  // cannotPayAfterPinning's search
    std::vector<int> candidateRank;  // per label: its position in candidateLabels, -1 if none
    int epoch = 0;
    std::vector<double> u0, u1;
    double K = 1.0;  // "infinity" inside this cut: above any change of its finite part
    int n = 0;       // variables of the evaluated expansion
    bool skipped = true;                // proven hopeless, not cut
    int64_t dh = 0;                     // the cut's move: change of the hard count,
    double ds = 0.0, dl = 0.0;          // of the seam cost and of the label costs,
    int changed = 0;                    // and the faces it switches
    int64_t runs = 0, nodes = 0, edges = 0;  // for stats, counted when the result is used
    int64_t pinBound = 0;                    // likewise: skipped by cannotPayAfterPinning

    void allocate(int numLabels, int numFaces, int maxLabelSize) {
      varCount.assign(numLabels, 0);
      auxOf.assign(numLabels, -1);
      switched.assign(numLabels, 0);
      forcedHard.assign(numLabels, 0);
      nodeOf.assign(numFaces, -1);
      nodeFace.resize(maxLabelSize);
      nodeNoSeam.resize(maxLabelSize);
      x.resize(maxLabelSize);
      mustKeep.assign(maxLabelSize, 0);
      seen.assign(maxLabelSize, 0);
      candidateRank.assign(numLabels, -1);
    }
  };
  Work work;
  std::vector<std::unique_ptr<Work>> spare;  // allocated on first use
  struct Ahead {
    int alpha = -1;
    Work* w = nullptr;
  };
  std::deque<Ahead> ahead;       // expansions solved ahead, in cycle order, on the labeling of aheadVersion
  uint64_t aheadVersion = 0;
  uint64_t labelingVersion = 0;  // bumped by every change of what an expansion reads
  static constexpr int kAheadMax = 4;     // expansions solved ahead at most
  static constexpr int kLookahead = 512;  // label-order positions searched for them

  Impl(std::shared_ptr<const LabelingModel> m, const AlphaExpansionOptions& o)
      : model(std::move(m)), problem(model->base), options(o), mask(model->faceMasks(problem.constraints)) {
    const int nl = numLabels(), nf = model->numFaces;
    count.assign(nl, 0);
    usedPos.assign(nl, -1);
    blockCount.resize(nl);
    blockBits.resize(nl);
    lastTried.assign(nl, -1);
    dropStamp.assign(nl, 0);
    blockHard.assign(model->numBlocks, 0);
    blockSeam.assign(model->numBlocks, 0.0);
    blockStamp.assign(model->numBlocks, 0);
    work.allocate(nl, nf, model->maxLabelSize);
    disabled.assign(nl, 0);
    for (int l = 0; l < nl; ++l) stats.labelsDominated += !searched(l);
    updateScale();
  }

  int numLabels() const { return static_cast<int>(model->labels.size()); }
  /// False for a label the search leaves out: another one replaces it at no cost.
  bool searched(int l) const { return !options.skipDominated || model->dominated.empty() || !model->dominated[l]; }
  double cost(int l) const { return problem.lambda * model->labels[l].weight; }
  /// The finite part of e's term with la on e.f and lb on e.g.
  double seamOf(PairCost c, const SeamEdge& e, int la, int lb) const {
    return c == kSeam ? model->seamValue(e, la, lb) : 0.0;
  }
  /// seamOf() with face f's label lf first, whichever side of e it is on.
  double seamAt(PairCost c, const SeamEdge& e, int f, int lf, int lo) const {
    return e.f == f ? seamOf(c, e, lf, lo) : seamOf(c, e, lo, lf);
  }
  int other(const SeamEdge& e, int f) const { return e.f == f ? e.g : e.f; }
  /// Eq. 7 with face f's label and flag given first, whichever side of e it is on.
  PairCost costAt(const SeamEdge& e, int f, int lf, bool sf, int lo, bool so) const {
    return e.f == f ? model->pairCost(e, lf, sf, lo, so, problem.shell) : model->pairCost(e, lo, so, lf, sf, problem.shell);
  }
  // Adjacency slot k of face f (model->adjOffset), with f's label and flag
  // first: costAt, seamAt and maxSeamValue for the hot loops. Without the
  // shell constraint Eq. 7 reads only labels and flags, and with Eq. 7's
  // seam length the cost is the slot's length, so the edge record (88 bytes)
  // is not loaded at all.
  PairCost slotCost(int k, int f, int lf, bool sf, int lo, bool so) const {
    if (!problem.shell) return LabelingModel::flagCost(lf, sf, lo, so);
    return costAt(model->edges[model->adjEdge[k]], f, lf, sf, lo, so);
  }
  double slotSeam(int k, PairCost c, int lf, int lo) const {  // seamValue is symmetric in its labels
    if (c != kSeam) return 0.0;
    return model->seamCost == SeamCost::Length ? model->adjLength[k]
                                               : model->seamValue(model->edges[model->adjEdge[k]], lf, lo);
  }
  /// The term in a cut whose "infinity" is K.
  double slotValue(int k, PairCost c, int lf, int lo, double K) const { return c == kHard ? K : slotSeam(k, c, lf, lo); }
  double slotMaxSeam(int k) const {
    return model->seamCost == SeamCost::Length ? model->adjLength[k] : model->maxSeamValue(model->edges[model->adjEdge[k]]);
  }
  PairCost currentCost(const SeamEdge& e) const {
    return model->pairCost(e, labels[e.f], noSeam[e.f], labels[e.g], noSeam[e.g], problem.shell);
  }

  void updateScale() { eps = 1e-12 * (1.0 + model->totalLength + problem.lambda * model->totalWeight); }

  // --- labeling state -------------------------------------------------------

  void addBlockCost(const SeamEdge& e, int64_t dh, double ds) {
    const int b0 = model->faceBlock[e.f], b1 = model->faceBlock[e.g];
    blockHard[b0] += dh;
    blockSeam[b0] += ds;
    if (b1 != b0) {
      blockHard[b1] += dh;
      blockSeam[b1] += ds;
    }
  }

  /// Adds (sign +1) or takes out (-1) edge e's current term: block sums and energy.
  void accountEdge(const SeamEdge& e, int sign) {
    const PairCost c = currentCost(e);
    if (c == kSame) return;
    const int64_t hard = sign * int64_t(c == kHard);
    const double seam = sign * seamOf(c, e, labels[e.f], labels[e.g]);
    addBlockCost(e, hard, seam);
    energy.hard += hard;
    energy.seam += seam;
  }

  void addUsed(int l) {
    usedPos[l] = static_cast<int>(used.size());
    used.push_back(l);
    if (blockCount[l].empty()) {
      blockCount[l].assign(model->numBlocks, 0);
      blockBits[l].assign(model->blockWords, 0);
    }
  }
  void removeUsed(int l) {
    const int p = usedPos[l];
    used[p] = used.back();
    usedPos[used[p]] = p;
    used.pop_back();
    usedPos[l] = -1;
  }
  void addToLabel(int f, int l) {
    if (count[l]++ == 0) addUsed(l);
    const int b = model->faceBlock[f];
    if (blockCount[l][b]++ == 0) blockBits[l][b >> 6] |= uint64_t(1) << (b & 63);
  }
  void removeFromLabel(int f, int l) {
    const int b = model->faceBlock[f];
    if (--blockCount[l][b] == 0) blockBits[l][b >> 6] &= ~(uint64_t(1) << (b & 63));
    if (--count[l] == 0) removeUsed(l);
    dropStamp[l] = stepIndex;
  }

  /// Recomputes everything derived from `labels` and `noSeam`; every label becomes dirty.
  void rebuild() {
    ++labelingVersion;
    for (int l : std::vector<int>(used)) removeUsed(l);
    std::fill(count.begin(), count.end(), 0);
    for (int l = 0; l < numLabels(); ++l) std::fill(blockCount[l].begin(), blockCount[l].end(), 0);
    for (auto& bits : blockBits) std::fill(bits.begin(), bits.end(), 0);
    for (int f = 0; f < model->numFaces; ++f) addToLabel(f, labels[f]);
    std::fill(blockHard.begin(), blockHard.end(), 0);
    std::fill(blockSeam.begin(), blockSeam.end(), 0.0);
    for (const SeamEdge& e : model->edges) accountEdge(e, +1);
    refreshEnergy();  // the same totals, summed afresh
    std::fill(lastTried.begin(), lastTried.end(), -1);
    sinceImprovement = 0;
  }

  /// The energy totals from scratch, dropping round-off of the incremental sums.
  void refreshEnergy() {
    energy = Energy{};
    for (const SeamEdge& e : model->edges) {
      const PairCost c = currentCost(e);
      energy.hard += c == kHard;
      energy.seam += seamOf(c, e, labels[e.f], labels[e.g]);
    }
    for (int l = 0; l < numLabels(); ++l)
      if (count[l] > 0) energy.labelCost += cost(l);
  }

  void refreshNoSeam() {
    noSeam.assign(model->numFaces, 0);
    tbb::parallel_for(0, model->numFaces, [&](int f) {
      const ModelLabel& L = model->labels[labels[f]];
      noSeam[f] = LabelingModel::entryNoSeam(L.flags[entryOf(L, f)], mask[f]);
    });
  }

  /// Gives every face with pending[f] the first label in `order` that contains
  /// it and is allowed for it under `masks`.
  void assignFirstAllowed(std::vector<int>& out, std::vector<char>& pending, int remaining,
                          const std::vector<uint8_t>& masks, bool preferSeamFree = true) const {
    // With preferSeamFree, a first pass takes only entries that may lie on a
    // seam (no Eq. 7 flag): a labeling whose every face is seam-free under its
    // label has no flipped/occluded hard term at all, and since expansions
    // never raise the energy none can appear later. A dominated label is
    // never needed: its dominator allows the same faces, seam-free where it is.
    for (const bool seamFreeOnly : {preferSeamFree, false})
      remaining = assignInOrder(out, pending, remaining, masks, seamFreeOnly);
    if (remaining == 0) return;
    const int f = static_cast<int>(std::find(pending.begin(), pending.end(), 1) - pending.begin());
    throw InputError("face " + std::to_string(f) + ": no candidate set allows it" +
                     ((masks[f] & kMaskNoDeform) ? " under its no-deform constraint" : ""));
  }

  /// One pass over the labels in `order`: every face with pending[f] takes the
  /// first that contains it and is allowed for it under `masks` (with
  /// `seamFreeOnly`, only entries under which it may lie on a seam), and its
  /// pending flag is cleared. `remaining` counts the pending faces that can
  /// still be placed (the pass stops when it reaches 0); returns what is left of it.
  int assignInOrder(std::vector<int>& out, std::vector<char>& pending, int remaining,
                    const std::vector<uint8_t>& masks, bool seamFreeOnly) const {
    for (int k = 0; k < numLabels() && remaining > 0; ++k) {
      if (!searched(order[k])) continue;
      const ModelLabel& L = model->labels[order[k]];
      for (int i = 0; i < L.size && remaining > 0; ++i) {
        const int f = L.faces[i];
        if (!pending[f] || !LabelingModel::entryAllowed(L.flags[i], masks[f])) continue;
        if (seamFreeOnly && LabelingModel::entryNoSeam(L.flags[i], masks[f])) continue;
        out[f] = order[k];
        pending[f] = 0;
        --remaining;
      }
    }
    return remaining;
  }

  /// Moves faces whose label is not allowed under `masks` to an allowed label
  /// containing them: a neighbour's label if possible (no new seam or label),
  /// else the first in the label order. Throws InputError, leaving `out` partly changed.
  void repair(std::vector<int>& out, const std::vector<uint8_t>& masks) const {
    const int nf = model->numFaces;
    std::vector<char> bad(nf, 0);
    tbb::parallel_for(0, nf, [&](int f) {
      const ModelLabel& L = model->labels[out[f]];
      bad[f] = !LabelingModel::entryAllowed(L.flags[entryOf(L, f)], masks[f]);
    });
    std::vector<char> pending(nf, 0);
    int remaining = 0;
    for (int f = 0; f < nf; ++f) {
      if (!bad[f]) continue;
      bool done = false;
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1] && !done; ++k) {
        const int g = other(model->edges[model->adjEdge[k]], f);
        if (bad[g]) continue;
        const ModelLabel& L = model->labels[out[g]];
        const int i = entryOf(L, f);
        if (i >= 0 && LabelingModel::entryAllowed(L.flags[i], masks[f])) {
          out[f] = out[g];
          done = true;
        }
      }
      if (!done) {
        pending[f] = 1;
        ++remaining;
      }
    }
    if (remaining > 0) assignFirstAllowed(out, pending, remaining, masks);
  }

  void initialize(uint64_t seed, StartLabeling start) {
    order = randomPermutation(numLabels(), seed);
    std::vector<int> next(model->numFaces, -1);
    std::vector<char> pending(model->numFaces, 1);
    if (model->numFaces > 0)
      assignFirstAllowed(next, pending, model->numFaces, mask, start == StartLabeling::kSeamFreeFirst);
    labels = std::move(next);
    finishLabeling();
  }

  void finishLabeling() {
    refreshNoSeam();
    rebuild();
    pos = 0;
    clearQueue();
    initialized = true;
  }

  // --- edits ----------------------------------------------------------------

  void clearQueue() {
    queued.clear();
    queuedPos = 0;
    queuedImproved = false;
  }

  /// A constraint edit: faces `changed` take new masks (and, where repair()
  /// moved them, new labels). Only the terms on their edges can change (a
  /// face's Eq. 7 flag reads its own mask and label), so those are taken out
  /// of the sums, the faces updated, and the terms added back; only labels
  /// whose expansion can see the change become dirty. The stamps are those an
  /// accepted move leaves: the changed faces' blocks and their neighbours',
  /// and a drop stamp on labels that lost faces. Then the local moves around
  /// the faces are queued.
  void applyConstraintEdit(const std::vector<int>& changed, const std::vector<int>& newLabels,
                           std::vector<uint8_t> newMask) {
    mask = std::move(newMask);
    if (changed.empty()) return;
    ++stepIndex;
    ++labelingVersion;
    std::vector<int> edges;
    for (const int f : changed)
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) edges.push_back(model->adjEdge[k]);
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    for (const int id : edges) accountEdge(model->edges[id], -1);
    for (const int f : changed) {
      if (newLabels[f] != labels[f]) {
        removeFromLabel(f, labels[f]);  // drop stamp
        addToLabel(f, newLabels[f]);
        labels[f] = newLabels[f];
      }
      const ModelLabel& L = model->labels[labels[f]];
      noSeam[f] = LabelingModel::entryNoSeam(L.flags[entryOf(L, f)], mask[f]);
      blockStamp[model->faceBlock[f]] = stepIndex;
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k)
        blockStamp[model->faceBlock[model->adjFace[k]]] = stepIndex;
    }
    for (const int id : edges) accountEdge(model->edges[id], +1);
    energy.labelCost = 0.0;
    for (const int l : used) energy.labelCost += cost(l);
    sinceImprovement = 0;
    growWindow(changed);
    localPasses = 0;
    queueLocalMoves();
  }

  /// The window of the local moves: `seeds` grown ring by ring over the face
  /// adjacency to at least options.localWindowFaces faces (and four times the
  /// seeds), so that a move can reach the seams around a painted region.
  void growWindow(const std::vector<int>& seeds) {
    for (const int f : windowFaces) window[f] = 0;
    windowFaces.clear();
    const size_t target = std::max<size_t>(size_t(std::max(options.localWindowFaces, 0)), 4 * seeds.size());
    // A window of half the mesh is no cheaper than the full expansions that follow.
    if (options.localWindowFaces <= 0 || 2 * target > size_t(model->numFaces)) return;
    window.resize(model->numFaces, 0);
    for (const int f : seeds)
      if (!window[f]) window[f] = 1, windowFaces.push_back(f);
    size_t ringStart = 0;
    while (windowFaces.size() < target && ringStart < windowFaces.size()) {
      const size_t ringEnd = windowFaces.size();
      for (size_t i = ringStart; i < ringEnd; ++i) {
        const int f = windowFaces[i];
        for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) {
          const int g = model->adjFace[k];
          if (!window[g]) window[g] = 1, windowFaces.push_back(g);
        }
      }
      ringStart = ringEnd;
    }
  }

  /// Local moves for the labels in use in the window, most faces there first
  /// (the two sides of a painted seam, then smaller neighbours).
  void queueLocalMoves() {
    clearQueue();
    if (windowFaces.empty()) return;
    std::vector<std::pair<int, int>> inWindow;  // (-faces in the window, label)
    Work& w = work;  // expansion scratch, free between expansions; released below
    for (const int f : windowFaces) {
      const int l = labels[f];
      if (w.varCount[l]++ == 0) w.touched.push_back(l);
    }
    for (const int l : w.touched) inWindow.emplace_back(-w.varCount[l], l);
    for (const int l : w.touched) w.varCount[l] = 0;
    w.touched.clear();
    std::sort(inWindow.begin(), inWindow.end());
    for (const auto& [negCount, l] : inWindow) queued.push_back({l, true});
  }

  /// After a lambda change every label's cost changed: all are dirty, and the
  /// labels in use, largest first, are tried before the cycle goes on (the
  /// first to swallow a neighbour answers a raised lambda).
  void applyLambdaEdit() {
    rebuild();
    clearQueue();
    std::vector<int> inUse = used;
    std::sort(inUse.begin(), inUse.end(), [&](int a, int b) { return count[a] != count[b] ? count[a] > count[b] : a < b; });
    for (const int l : inUse) queued.push_back({l, false});
  }

  // --- skip tests -----------------------------------------------------------

  const uint64_t* labelBits(int l) const { return &model->labelBlockBits[static_cast<size_t>(l) * model->blockWords]; }

  /// False when alpha failed before and nothing its expansion depends on has
  /// changed since: no face in or next to L_alpha switched (block stamps), and
  /// no label that could now lie wholly inside L_alpha lost faces.
  bool dirty(int alpha) const {
    const int64_t t = lastTried[alpha];
    if (t < 0) return true;
    for (int k = model->labelBlockOffset[alpha]; k < model->labelBlockOffset[alpha + 1]; ++k)
      if (blockStamp[model->labelBlocks[k]] > t) return true;
    for (int b : used)
      if (dropStamp[b] > t && b != alpha && isSubset(blockBits[b].data(), labelBits(alpha), model->blockWords))
        return true;
    return false;
  }

  /// Block sums near L_alpha: the hard terms and the seam cost on edges with a face in one of its blocks.
  struct NearCost {
    int64_t hard = 0;
    double seam = 0.0;
  };
  NearCost nearCost(int alpha) const {
    NearCost c;
    for (int k = model->labelBlockOffset[alpha]; k < model->labelBlockOffset[alpha + 1]; ++k) {
      c.hard += blockHard[model->labelBlocks[k]];
      c.seam += blockSeam[model->labelBlocks[k]];
    }
    return c;
  }

  /// Upper bound on the finite gain of expanding alpha from block sums: the
  /// pairwise costs near L_alpha can at most vanish, labels can only vanish if
  /// their blocks lie in alpha's, and alpha costs its label cost if unused.
  /// Infinite when a hard term is near: the move might remove it.
  double coarseGain(int alpha, const NearCost& near) const {
    if (near.hard > 0) return HUGE_VAL;
    double gain = near.seam;
    for (int b : used)
      if (b != alpha && isSubset(blockBits[b].data(), labelBits(alpha), model->blockWords)) gain += cost(b);
    return count[alpha] == 0 ? gain - cost(alpha) : gain;
  }

  /// The same bound once the n variables are known (collectVariables): only
  /// a label all of whose faces are variables can vanish, and only if none
  /// of its faces, switching to alpha, makes a hard term with a constant
  /// neighbour (fineGain's forcedHard; with no hard term near, none is
  /// fixable). Visits the edges of those labels' faces only, not of every
  /// variable as fineGain and pinKeepers do: an unused alpha must empty a
  /// label to pay its own cost (skull's MRF at 600 directions: a run took
  /// 80.5 s without this test, 47.8 s with it, same labeling).
  double variableGain(Work& w, int alpha, const NearCost& near, int n) {
    if (near.hard > 0) return HUGE_VAL;
    double gain = near.seam - (count[alpha] == 0 ? cost(alpha) : 0.0);
    bool anyVanishing = false;
    for (int b : w.touched) anyVanishing = anyVanishing || w.varCount[b] == count[b];
    if (!anyVanishing) return gain;
    for (int i = 0; i < n; ++i) {
      const int f = w.nodeFace[i], b = labels[f];
      if (w.varCount[b] != count[b] || w.forcedHard[b] > 0) continue;
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) {
        const int g = model->adjFace[k];
        if (w.nodeOf[g] < 0 && slotCost(k, f, alpha, w.nodeNoSeam[i], labels[g], noSeam[g]) == kHard) {
          ++w.forcedHard[b];
          break;
        }
      }
    }
    for (int b : w.touched) {
      if (w.varCount[b] == count[b] && w.forcedHard[b] == 0) gain += cost(b);
      w.forcedHard[b] = 0;  // fineGain counts them again
    }
    return gain;
  }

  /// The same bound, exact: edges touching the variables, labels all of whose
  /// faces are variables and whose removal adds no hard term (a face of it
  /// next to a constant face with which alpha is forbidden), and infinite
  /// only if a hard edge could become finite (both faces variables, or the
  /// variable's switch clears it). Also sets the cut's w.K: larger than any change of
  /// the finite part this move can make (all touching edges become seams or
  /// stop being seams, the vanishing labels and alpha's cost), so that one
  /// hard term outweighs it, as in Energy::operator<. A K local to the move,
  /// rather than one over the whole problem, keeps the capacities within a
  /// few orders of magnitude of the edge lengths: exact enough in doubles and
  /// fast for the max-flow.
  double fineGain(Work& w, int alpha, int n, bool* anyFixable) {
    int64_t fixable = 0;  // hard edges this move could make finite
    double seam = 0.0, touching = 0.0;
    for (int i = 0; i < n; ++i) {
      const int f = w.nodeFace[i], b = labels[f];
      const bool removable = w.varCount[b] == count[b];
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) {
        const int g = model->adjFace[k], j = w.nodeOf[g], lg = labels[g];
        if (j >= 0 && g < f) continue;  // counted from g
        touching += slotMaxSeam(k);
        const PairCost c = slotCost(k, f, b, noSeam[f], lg, noSeam[g]);
        seam += slotSeam(k, c, b, lg);
        if (j >= 0) {
          fixable += c == kHard;  // both may switch: (alpha, alpha) costs nothing
          continue;
        }
        // g keeps its label: f's switch is the only change this edge sees.
        const bool hardAfter = slotCost(k, f, alpha, w.nodeNoSeam[i], lg, noSeam[g]) == kHard;
        fixable += c == kHard && !hardAfter;
        if (c != kHard && hardAfter) {
          w.mustKeep[i] = 1;  // see pinKeepers
          if (removable) ++w.forcedHard[b];
        }
      }
    }
    // Removing label b switches all its faces, which adds forcedHard[b] hard
    // terms; with nothing to fix that move raises the hard count.
    double labelGain = 0.0, vanishing = 0.0;
    for (int b : w.touched)
      if (w.varCount[b] == count[b]) {
        vanishing += cost(b);
        if (fixable > 0 || w.forcedHard[b] == 0) labelGain += cost(b);
      }
    const double alphaCost = count[alpha] == 0 ? cost(alpha) : 0.0;
    w.K = 1.0 + 2.0 * (touching + vanishing + alphaCost);
    *anyFixable = fixable > 0;
    return fixable > 0 ? HUGE_VAL : seam + labelGain - alphaCost;
  }

  /// The gain bound after the graph reduction, without running it, for a
  /// move with no hard term near: true if it is <= 0. Most moves evaluated
  /// are those of an unused alpha (skull's MRF: 3,051 of 4,200), which can
  /// pay its cost only by emptying labels; variableGain found some label all
  /// of whose faces are variables, and pinKeepers would then pin, over all
  /// ~47k variables, a face of each such label nearly every time. Here a
  /// search backwards from each such label's faces stops at the first face
  /// pinKeepers would pin from. Exact: where it says so, fineGain after the
  /// reduction would have found no gain either (the seam term is at most
  /// near.seam, and only labels none of whose faces is pinned can vanish).
  bool cannotPayAfterPinning(Work& w, int alpha, const NearCost& near) {
    const double base = near.seam - (count[alpha] == 0 ? cost(alpha) : 0.0);
    if (base > eps) return false;
    w.candidateLabels.clear();
    for (const int b : w.touched)
      if (w.varCount[b] == count[b]) w.candidateLabels.push_back(b);
    std::sort(w.candidateLabels.begin(), w.candidateLabels.end(),
              [&](int a, int b) { return cost(a) != cost(b) ? cost(a) > cost(b) : a < b; });
    double vanishing = 0.0, rest = 0.0;  // the costs of the labels found free of pins, and of those not searched yet
    for (const int b : w.candidateLabels) rest += cost(b);
    if (base + rest <= eps) return true;  // not even with every such label vanishing
    // Each candidate's variables, grouped by candidate in one pass (all its faces are variables).
    const int nc = static_cast<int>(w.candidateLabels.size());
    w.candidateStart.assign(nc + 1, 0);
    for (int c = 0; c < nc; ++c) {
      w.candidateRank[w.candidateLabels[c]] = c;
      w.candidateStart[c + 1] = w.candidateStart[c] + count[w.candidateLabels[c]];
    }
    w.candidateVars.resize(w.candidateStart[nc]);
    w.candidateFill.assign(w.candidateStart.begin(), w.candidateStart.end() - 1);
    for (int i = 0; i < w.n; ++i)
      if (const int c = w.candidateRank[labels[w.nodeFace[i]]]; c >= 0) w.candidateVars[w.candidateFill[c]++] = i;
    for (const int b : w.candidateLabels) w.candidateRank[b] = -1;
    for (int c = 0; c < nc; ++c) {
      const int b = w.candidateLabels[c];
      if (base + vanishing + rest <= eps) return true;  // not even with every label left vanishing
      rest -= cost(b);
      if (pinnedSomewhere(w, alpha, w.candidateVars.data() + w.candidateStart[c],
                          w.candidateVars.data() + w.candidateStart[c + 1]))
        continue;
      vanishing += cost(b);
      if (base + vanishing > eps) return false;
    }
    return true;
  }

  /// Would pinKeepers pin one of the variables [from, end)? A variable g is pinned
  /// when switching it to alpha makes a hard term with a neighbour h that
  /// keeps its label: h a constant (fineGain's mustKeep), or h a pinned
  /// variable (pinKeepers' rule; with no hard term near, h and g keeping
  /// both is never hard). So the search follows, from those, the neighbours
  /// h for which that term is hard, and succeeds at the first constant.
  bool pinnedSomewhere(Work& w, int alpha, const int* from, const int* end) {
    if (++w.epoch == 0) std::fill(w.seen.begin(), w.seen.end(), 0), w.epoch = 1;
    std::vector<int>& stack = w.pinStack;
    stack.clear();
    for (const int* i = from; i != end; ++i) {
      w.seen[*i] = w.epoch;
      stack.push_back(*i);
    }
    while (!stack.empty()) {
      const int i = stack.back(), g = w.nodeFace[i];
      stack.pop_back();
      for (int k = model->adjOffset[g]; k < model->adjOffset[g + 1]; ++k) {
        const int h = model->adjFace[k], j = w.nodeOf[h];
        if (j >= 0 && w.seen[j] == w.epoch) continue;
        if (slotCost(k, g, alpha, w.nodeNoSeam[i], labels[h], noSeam[h]) != kHard) continue;
        if (j < 0) return true;
        w.seen[j] = w.epoch;
        stack.push_back(j);
      }
    }
    return false;
  }

  /// fineGain's mustKeep marks alone (a variable whose switch would make a
  /// hard term with a constant neighbour), for a move with no hard term near
  /// L_alpha: every term it touches is finite before the move.
  void markKeepers(Work& w, int alpha, int n) const {
    for (int i = 0; i < n; ++i) {
      const int f = w.nodeFace[i];
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) {
        const int g = model->adjFace[k];
        if (w.nodeOf[g] < 0 && slotCost(k, f, alpha, w.nodeNoSeam[i], labels[g], noSeam[g]) == kHard) {
          w.mustKeep[i] = 1;
          break;
        }
      }
    }
  }

  /// Exact graph reduction when no hard term near the variables can be
  /// removed (fineGain found none fixable): then a move that adds a hard term
  /// cannot lower the energy, so an improving move keeps every face whose
  /// switch would add one next to a constant (mustKeep, set by fineGain), and,
  /// transitively, every variable g next to a kept face f where f keeping and
  /// g switching is hard (Eq. 4 / Eq. 7 forbid that seam). Those faces become
  /// constants; the cut then runs on the rest, typically a small fraction once
  /// the labeling is valid. Returns the new number of variables.
  int pinKeepers(Work& w, int alpha, int n) {
    std::vector<int>& stack = w.pinStack;
    stack.clear();
    for (int i = 0; i < n; ++i)
      if (w.mustKeep[i]) stack.push_back(i);
    while (!stack.empty()) {
      const int i = stack.back(), f = w.nodeFace[i];
      stack.pop_back();
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) {
        const int g = model->adjFace[k], j = w.nodeOf[g];
        if (j < 0 || w.mustKeep[j]) continue;
        if (slotCost(k, f, labels[f], noSeam[f], labels[g], noSeam[g]) != kHard &&
            slotCost(k, f, labels[f], noSeam[f], alpha, w.nodeNoSeam[j]) == kHard) {
          w.mustKeep[j] = 1;
          stack.push_back(j);
        }
      }
    }
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const int f = w.nodeFace[i];
      if (w.mustKeep[i]) {
        w.mustKeep[i] = 0;
        w.nodeOf[f] = -1;
        --w.varCount[labels[f]];
        continue;
      }
      w.nodeOf[f] = m;
      w.nodeFace[m] = f;
      w.nodeNoSeam[m] = w.nodeNoSeam[i];
      ++m;
    }
    for (int b : w.touched) w.forcedHard[b] = 0;
    return m;
  }

  // --- one expansion --------------------------------------------------------

  /// The variables of the expansion: faces of L_alpha not labelled alpha that may take it.
  /// With `local`, only faces of the last edit's window (a restricted move: every face outside stays).
  int collectVariables(Work& w, int alpha, bool local) {
    const ModelLabel& L = model->labels[alpha];
    int n = 0;
    for (int i = 0; i < L.size; ++i) {
      const int f = L.faces[i];
      if (labels[f] == alpha || !LabelingModel::entryAllowed(L.flags[i], mask[f])) continue;
      if (local && !window[f]) continue;
      w.nodeOf[f] = n;
      w.nodeFace[n] = f;
      w.nodeNoSeam[n] = LabelingModel::entryNoSeam(L.flags[i], mask[f]);
      ++n;
      if (w.varCount[labels[f]]++ == 0) w.touched.push_back(labels[f]);
    }
    return n;
  }

  void releaseVariables(Work& w, int n) {
    for (int i = 0; i < n; ++i) {
      w.nodeOf[w.nodeFace[i]] = -1;
      w.mustKeep[i] = 0;
    }
    for (int b : w.touched) {
      w.varCount[b] = 0;
      w.auxOf[b] = -1;
      w.switched[b] = 0;
      w.forcedHard[b] = 0;
    }
    w.touched.clear();
  }

  /// Pairwise terms of variable i: unary where the neighbour is a constant,
  /// else E(x_f, x_g) with A = E(0,0), B = E(0,1), C = E(1,0), E(1,1) = 0 as two
  /// arcs f->g (B, cut when f keeps and g switches) and g->f (C), and A, if
  /// non-zero, as A(1 - x_f) + (B - A)(1 - x_f) x_g + C x_f (1 - x_g) (or the
  /// mirror image): max(B, C) >= A by Eq. 8, so every arc stays >= 0. Unlike
  /// the textbook A + (C-A) x_f + (D-C) x_g + (B+C-A-D)(1-x_f) x_g, this puts no
  /// t-links on edges inside a region (A = 0), whose K terms (Eq. 4 forbidding
  /// a split) would otherwise all flow through the source and sink.
  void addPairwise(Work& w, int alpha, int i) {
    const int f = w.nodeFace[i], b = labels[f];
    const bool sb = noSeam[f], sa = w.nodeNoSeam[i];
    for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) {
      const int g = model->adjFace[k], j = w.nodeOf[g], lg = labels[g];
      if (j < 0) {  // g keeps its label: unary terms of f
        w.u0[i] += slotValue(k, slotCost(k, f, b, sb, lg, noSeam[g]), b, lg, w.K);
        w.u1[i] += slotValue(k, slotCost(k, f, alpha, sa, lg, noSeam[g]), alpha, lg, w.K);
        continue;
      }
      if (g < f) continue;  // added from g
      const double A = slotValue(k, slotCost(k, f, b, sb, lg, noSeam[g]), b, lg, w.K);
      double B = slotValue(k, slotCost(k, f, b, sb, alpha, w.nodeNoSeam[j]), b, alpha, w.K);
      double C = slotValue(k, slotCost(k, f, alpha, sa, lg, noSeam[g]), alpha, lg, w.K);
      if (A > 0.0 && B >= A) {
        w.u0[i] += A;
        B -= A;
      } else if (A > 0.0 && C >= A) {
        w.u0[j] += A;
        C -= A;
      } else if (A > 0.0) {
        // Only Eq. 18 has both below A (alpha's side cheaper than both
        // current ones): the textbook form; B + C - A = 2 (d_alpha.u)^2 |e| >= 0.
        w.u1[i] += C - A;
        w.u1[j] -= C;
        B += C - A;
        C = 0.0;
      }
      if (B > 0.0 || C > 0.0) {
        w.graph->add_edge(i, j, B, C);
        ++w.edges;
      }
    }
  }

  /// Builds the graph over the n variables plus the label-cost nodes (Delong et
  /// al.) and cuts it; x[i] = 1 where face nodeFace[i] takes alpha.
  /// An unused alpha's cost h is h * [some x_p = 1]. It needs no node (which
  /// would be a hub joined to every variable, slow for the max-flow): with x*
  /// the minimizer of the rest E, the best move is x* if x* != 0 and
  /// E(x*) + h < E(0), else none, since min over x != 0 of E(x) is E(x*)
  /// whenever x* != 0. evaluateMove() adds h to the change and improving() decides exactly.
  void cut(Work& w, int alpha, int n) {
    int nodes = n;
    for (int b : w.touched)
      if (w.varCount[b] == count[b] && cost(b) > 0.0) w.auxOf[b] = nodes++;
    if (!w.graph) w.graph = std::make_unique<FlowGraph>(model->maxLabelSize + 8, 2 * model->maxLabelSize + 8, throwGraphError);
    w.graph->reset();
    w.graph->add_node(nodes);
    w.u0.assign(nodes, 0.0);
    w.u1.assign(nodes, 0.0);
    for (int i = 0; i < n; ++i) {
      addPairwise(w, alpha, i);
      const int b = labels[w.nodeFace[i]];
      // Label b vanishes only if all its faces switch: -h y + sum_p h y (1 - x_p), y = 1 <=> vanished.
      if (w.auxOf[b] >= 0) {
        w.graph->add_edge(i, w.auxOf[b], cost(b), 0.0);
        ++w.edges;
      }
    }
    for (int b : w.touched)
      if (w.auxOf[b] >= 0) w.u1[w.auxOf[b]] -= cost(b);
    for (int i = 0; i < nodes; ++i) {
      const double m = std::min(w.u0[i], w.u1[i]);
      w.graph->add_tweights(i, w.u1[i] - m, w.u0[i] - m);  // source side = keep (pays w.u0), sink side = alpha (pays w.u1)
    }
    w.graph->maxflow();
    for (int i = 0; i < n; ++i) w.x[i] = w.graph->what_segment(i) == FlowGraph::SINK;
    ++w.runs;
    w.nodes += nodes;
  }

  /// Calls visit(e, old, new, old seam cost, new seam cost) once for every edge touching a switching face.
  template <class Visit>
  void forEachChangedEdge(const Work& w, int alpha, int n, Visit&& visit) const {
    for (int i = 0; i < n; ++i) {
      if (!w.x[i]) continue;
      const int f = w.nodeFace[i];
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) {
        const SeamEdge& e = model->edges[model->adjEdge[k]];
        const int g = other(e, f), j = w.nodeOf[g];
        const bool gSwitches = j >= 0 && w.x[j];
        if (gSwitches && g < f) continue;
        const int lg = gSwitches ? alpha : labels[g];
        const PairCost before = costAt(e, f, labels[f], noSeam[f], labels[g], noSeam[g]);
        const PairCost after = costAt(e, f, alpha, w.nodeNoSeam[i], lg, gSwitches ? w.nodeNoSeam[j] : noSeam[g]);
        visit(e, before, after, seamAt(before, e, f, labels[f], labels[g]), seamAt(after, e, f, alpha, lg));
      }
    }
  }

  /// Exact energy change of the cut's move, into w. Reads the labeling only,
  /// so that it can run beside another expansion.
  void evaluateMove(Work& w, int alpha, int n) {
    w.dh = 0;
    w.ds = w.dl = 0.0;
    w.changed = 0;
    forEachChangedEdge(w, alpha, n, [&](const SeamEdge&, PairCost before, PairCost after, double sb, double sa) {
      w.dh += (after == kHard) - (before == kHard);
      w.ds += sa - sb;
    });
    for (int i = 0; i < n; ++i)
      if (w.x[i]) {
        ++w.changed;
        ++w.switched[labels[w.nodeFace[i]]];
      }
    for (int b : w.touched)
      if (w.switched[b] == count[b]) w.dl -= cost(b);
    if (w.changed > 0 && count[alpha] == 0) w.dl += cost(alpha);
  }

  /// True if the evaluated move strictly lowers the energy.
  bool improving(const Work& w) const {
    return !w.skipped && w.changed > 0 && (w.dh < 0 || (w.dh == 0 && w.ds + w.dl < -eps));
  }

  /// Applies the evaluated move of w to the labeling.
  void applyMove(Work& w, int alpha) {
    const int n = w.n;
    forEachChangedEdge(w, alpha, n, [&](const SeamEdge& e, PairCost before, PairCost after, double sb, double sa) {
      if (before != after || sb != sa) addBlockCost(e, (after == kHard) - (before == kHard), sa - sb);
    });
    for (int i = 0; i < n; ++i) {
      if (!w.x[i]) continue;
      const int f = w.nodeFace[i];
      removeFromLabel(f, labels[f]);
      addToLabel(f, alpha);
      labels[f] = alpha;
      noSeam[f] = w.nodeNoSeam[i];
      blockStamp[model->faceBlock[f]] = stepIndex;
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k)
        blockStamp[model->faceBlock[other(model->edges[model->adjEdge[k]], f)]] = stepIndex;
    }
    energy.hard += w.dh;
    energy.seam += w.ds;
    energy.labelCost += w.dl;
    ++stats.improvements;
    ++labelingVersion;
  }

  /// Solves the expansion on alpha (restricted to the window if `local`) into
  /// w without changing the labeling: the variables, the gain bounds (they
  /// hold for a restricted move too: it is one of alpha's moves), the graph
  /// reduction, the cut and the move's energy change.
  void evaluate(Work& w, int alpha, const NearCost& near, bool local) {
    w.n = collectVariables(w, alpha, local);
    w.skipped = true;
    w.changed = 0;
    if (w.n == 0 || (options.skipHopeless && variableGain(w, alpha, near, w.n) <= eps)) return;
    bool fixable = false, reduce = options.reduceGraph;
    double gain = 0.0;
    if (reduce && near.hard == 0) {
      // No hard term near L_alpha, so none is fixable and the reduction
      // applies: fineGain runs once, on what is left (its sums over all the
      // variables, a sixth of a run on skull's MRF, would be thrown away).
      if (options.skipHopeless && cannotPayAfterPinning(w, alpha, near)) {
        ++w.pinBound;
        return;
      }
      markKeepers(w, alpha, w.n);
    } else {
      gain = fineGain(w, alpha, w.n, &fixable);  // also marks the keepers
      reduce = reduce && !fixable;
    }
    if (reduce) {
      w.n = pinKeepers(w, alpha, w.n);
      gain = w.n > 0 ? fineGain(w, alpha, w.n, &fixable) : 0.0;
    }
    if (w.n == 0 || (gain <= eps && options.skipHopeless)) return;
    w.skipped = false;
    cut(w, alpha, w.n);
    evaluateMove(w, alpha, w.n);
  }

  /// Uses an evaluated expansion: counts it, applies it if it lowers the
  /// energy, frees the scratch. Returns the faces that switched.
  int commit(Work& w, int alpha) {
    stats.expansionsRun += w.runs;
    stats.graphNodes += w.nodes;
    stats.graphEdges += w.edges;
    stats.skippedPinBound += w.pinBound;
    w.runs = w.nodes = w.edges = w.pinBound = 0;
    const bool apply = improving(w);
    if (apply) applyMove(w, alpha);
    releaseVariables(w, w.n);
    return apply ? w.changed : 0;
  }

  /// Forgets the expansions solved ahead (the labeling changed, or another label came first).
  void dropAhead() {
    for (const Ahead& a : ahead) {
      a.w->runs = a.w->nodes = a.w->edges = a.w->pinBound = 0;  // never used: not counted
      releaseVariables(*a.w, a.w->n);
    }
    ahead.clear();
  }

  /// The labels the cycle will expand after alpha, in order, if alpha's
  /// expansion and theirs fail (the skip tests give the same answers then:
  /// nothing changes in between), searched from label-order position
  /// `from`. None unless this arena has a second thread (segmentRestarts
  /// runs each restart in an arena of one). Always, not only after failures:
  /// work ahead that an improving move throws away costs only the second
  /// core (skull 100k: 6.6-6.8 s when it waited for two failed cuts in a
  /// row, 6.0-6.1 s without waiting, in one session).
  std::vector<int> aheadCandidates(int alpha, int from) const {
    std::vector<int> next;
    if (tbb::this_task_arena::max_concurrency() < 2) return next;
    const int nl = numLabels();
    for (int k = 0; k < std::min(nl, kLookahead) && static_cast<int>(next.size()) < kAheadMax; ++k) {
      const int beta = order[(from + k) % nl];
      if (beta == alpha || disabled[beta] || !searched(beta)) continue;
      if (options.skipHopeless && (!dirty(beta) || coarseGain(beta, nearCost(beta)) <= eps)) continue;
      next.push_back(beta);
    }
    return next;
  }

  /// Solves alpha's expansion into `work` and, on a second core meanwhile,
  /// the expansions of `next` in order into spare scratch: they stop at the
  /// first that improves (the labeling after it is another one) or once
  /// alpha is solved. Most expansions end at a gain bound in a few
  /// milliseconds while some need a cut ten times longer, so a chain, not a
  /// single partner, keeps the second core busy.
  void solveWithAhead(int alpha, const NearCost& near, const std::vector<int>& next) {
    while (spare.size() < next.size()) {
      spare.push_back(std::make_unique<Work>());
      spare.back()->allocate(numLabels(), model->numFaces, model->maxLabelSize);
    }
    std::atomic<bool> alphaDone{false};
    size_t solved = 0;
    tbb::parallel_invoke(
        [&] {
          evaluate(work, alpha, near, false);
          alphaDone = true;
        },
        [&] {
          for (size_t i = 0; i < next.size() && !(i > 0 && alphaDone); ++i) {
            evaluate(*spare[i], next[i], nearCost(next[i]), false);
            solved = i + 1;
            if (improving(*spare[i])) break;
          }
        });
    for (size_t i = 0; i < solved; ++i) ahead.push_back({next[i], spare[i].get()});
    aheadVersion = labelingVersion;
  }

  /// Expansion on alpha; returns the faces that switched (0 if rejected or
  /// skipped). A step of the cycle (`from` >= 0: the label-order position
  /// after alpha) also solves the next labels' expansions on a second core,
  /// on the same labeling; when alpha fails, as nearly all do after the
  /// first cycle, the labeling is unchanged and those results are exactly
  /// what solving them in turn gives. The moves taken, and so every result,
  /// are those of one expansion at a time.
  int runExpansion(int alpha, const NearCost& near, bool local, int from, bool* skipped) {
    Work* w = &work;
    if (!local && !ahead.empty() && ahead.front().alpha == alpha && aheadVersion == labelingVersion) {
      w = ahead.front().w;
      ahead.pop_front();
    } else {
      dropAhead();
      const std::vector<int> next = local || from < 0 ? std::vector<int>{} : aheadCandidates(alpha, from);
      if (next.empty()) evaluate(work, alpha, near, local);
      else solveWithAhead(alpha, near, next);
    }
    const int changed = commit(*w, alpha);
    *skipped = w->skipped;
    if (changed > 0) dropAhead();
    return changed;
  }

  /// The expansion on alpha unless it is disabled or proven unable to lower the energy.
  /// `from`: see runExpansion (-1 outside the cycle: label-removal trials, queued moves).
  void tryExpansion(int alpha, ExpansionStep& r, int from = -1) {
    r.label = alpha;
    ++stepIndex;
    if (disabled[alpha]) {
      r.skipped = true;
    } else if (!searched(alpha)) {
      r.skipped = true;
      ++stats.skippedDominated;
    } else if (options.skipHopeless && !dirty(alpha)) {
      r.skipped = true;
      ++stats.skippedUnchanged;
    } else if (const NearCost near = nearCost(alpha); options.skipHopeless && coarseGain(alpha, near) <= eps) {
      r.skipped = true;
      ++stats.skippedBound;
    } else {
      r.changedFaces = runExpansion(alpha, near, false, from, &r.skipped);
      r.improved = r.changedFaces > 0;
      if (r.skipped) ++stats.skippedBound;
    }
    if (r.skipped) ++stats.expansionsSkipped;
    lastTried[alpha] = stepIndex;  // also after success: an alpha-move is optimal among alpha-moves
  }

  /// An expansion restricted to the window. It leaves lastTried alone: a
  /// restricted move that fails proves nothing about alpha's full expansion.
  void tryLocalExpansion(int alpha, ExpansionStep& r) {
    r.label = alpha;
    r.local = true;
    ++stepIndex;
    r.skipped = true;
    if (disabled[alpha] || !searched(alpha)) return;
    const NearCost near = nearCost(alpha);
    if (options.skipHopeless && coarseGain(alpha, near) <= eps) return;
    ++stats.localExpansions;
    r.changedFaces = runExpansion(alpha, near, true, -1, &r.skipped);
    r.improved = r.changedFaces > 0;
  }

  /// The next queued move. The cycle's position and convergence count stay
  /// where they were: the cycle still has to pass over every label.
  ExpansionStep queuedStep() {
    const QueuedMove m = queued[queuedPos++];
    ExpansionStep r;
    if (m.local) tryLocalExpansion(m.label, r);
    else tryExpansion(m.label, r);
    if (m.local && r.skipped) ++stats.expansionsSkipped;  // tryExpansion counts its own
    if (r.improved) sinceImprovement = 0;
    queuedImproved = queuedImproved || r.improved;
    if (queuedPos == queued.size()) {
      const bool again = m.local && queuedImproved && ++localPasses < kLocalPasses;
      queued.clear();
      queuedPos = 0;
      queuedImproved = false;
      if (again) queueLocalMoves();  // the labels in the window may have changed
    }
    return r;
  }

  ExpansionStep step() {
    if (!initialized) initialize(1, StartLabeling::kSeamFreeFirst);
    const int nl = numLabels();
    if (nl > 0 && queuedPos < queued.size()) return queuedStep();
    ExpansionStep r;
    if (nl == 0) {
      r.cycleDone = r.converged = true;
      return r;
    }
    const int alpha = order[pos];
    tryExpansion(alpha, r, (pos + 1) % nl);
    sinceImprovement = r.improved ? 0 : sinceImprovement + 1;
    if (++pos == nl) {
      pos = 0;
      r.cycleDone = true;
      ++stats.cycles;
    }
    r.converged = sinceImprovement >= nl;
    return r;
  }

  void converge(const Progress& progress, bool report, int64_t maxExpansions = -1) {
    const int nl = std::max(1, numLabels());
    const int64_t stop = maxExpansions < 0 ? std::numeric_limits<int64_t>::max() : stats.expansionsRun + maxExpansions;
    int cycles = 0, sinceReport = 0;
    for (;;) {
      progress.checkCancel();
      const ExpansionStep s = step();
      if (s.converged || (s.cycleDone && ++cycles >= options.maxCycles) || stats.expansionsRun >= stop) break;
      if (report && ++sinceReport >= 64) {
        // How many passes a search needs is unknown until one changes nothing
        // (usually a handful of the maxCycles allowed), so the fraction is that
        // of the current pass, and the pass is named.
        sinceReport = 0;
        progress.report("segmentation, pass " + std::to_string(cycles + 1), double(pos) / nl);
      }
    }
  }

  void run(const Progress& progress, int64_t maxExpansions) {
    if (!initialized) initialize(1, StartLabeling::kSeamFreeFirst);
    converge(progress, true, maxExpansions);
    refreshEnergy();
    progress.report("segmentation", 1.0);
  }

  // --- label removal --------------------------------------------------------

  /// Gives face f label l and keeps everything derived from the labeling
  /// (counts, blocks, energy, stamps) current, as an accepted expansion does.
  void moveFace(int f, int l) {
    const int old = labels[f];
    if (old == l) return;
    ++labelingVersion;
    const ModelLabel& L = model->labels[l];
    const bool s = LabelingModel::entryNoSeam(L.flags[entryOf(L, f)], mask[f]);
    for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) {
      const SeamEdge& e = model->edges[model->adjEdge[k]];
      const int g = other(e, f);
      const PairCost before = currentCost(e), after = costAt(e, f, l, s, labels[g], noSeam[g]);
      blockStamp[model->faceBlock[g]] = stepIndex;
      const double ds = seamAt(after, e, f, l, labels[g]) - seamAt(before, e, f, old, labels[g]);
      if (before == after && ds == 0.0) continue;
      const int64_t dh = (after == kHard) - (before == kHard);
      addBlockCost(e, dh, ds);
      energy.hard += dh;
      energy.seam += ds;
    }
    if (count[l] == 0) energy.labelCost += cost(l);
    removeFromLabel(f, old);
    addToLabel(f, l);
    if (count[old] == 0) energy.labelCost -= cost(old);
    labels[f] = l;
    noSeam[f] = s;
    blockStamp[model->faceBlock[f]] = stepIndex;
  }

  /// The label face f should take when its own label `beta` goes: a
  /// neighbour's label that contains it and allows it, seam-free there if
  /// possible; with `anyLabel`, also labels no neighbour has. -1 if none.
  int replacementLabel(int f, int beta, bool anyLabel) const {
    int best = -1, bestScore = -1;
    const auto consider = [&](int l, int score) {
      if (l == beta || disabled[l] || (count[l] == 0 && !searched(l))) return;
      const ModelLabel& L = model->labels[l];
      const int i = entryOf(L, f);
      if (i < 0 || !LabelingModel::entryAllowed(L.flags[i], mask[f])) return;
      score += 4 * !LabelingModel::entryNoSeam(L.flags[i], mask[f]);
      if (score > bestScore) best = l, bestScore = score;
    };
    for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) consider(labels[other(model->edges[model->adjEdge[k]], f)], 2);
    if (best >= 0 || !anyLabel) return best;
    for (const int l : order) consider(l, count[l] > 0);
    return best;
  }

  /// Moves every face of `beta` to a replacement label, growing inwards from
  /// the region's border so that most faces join a neighbour. False (labels
  /// partly moved) if some face has no other label.
  bool evacuate(int beta) {
    std::vector<int> front;
    const ModelLabel& B = model->labels[beta];
    for (int i = 0; i < B.size; ++i)
      if (labels[B.faces[i]] == beta) front.push_back(B.faces[i]);
    while (!front.empty()) {
      std::vector<int> later;
      for (const int f : front)
        if (labels[f] == beta) {
          const int l = replacementLabel(f, beta, false);
          if (l >= 0) moveFace(f, l);
          else later.push_back(f);
        }
      if (later.size() == front.size()) {  // no neighbour offers a label: take any
        for (const int f : later) {
          const int l = replacementLabel(f, beta, true);
          if (l < 0) return false;
          moveFace(f, l);
        }
        later.clear();
      }
      front = std::move(later);
    }
    return true;
  }

  /// The labels of the faces next to beta's faces, ascending, without beta.
  std::vector<int> neighbourLabels(int beta) const {
    std::vector<int> near;
    const ModelLabel& B = model->labels[beta];
    for (int i = 0; i < B.size; ++i) {
      const int f = B.faces[i];
      if (labels[f] != beta) continue;
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) {
        const int l = labels[other(model->edges[model->adjEdge[k]], f)];
        if (l != beta) near.push_back(l);
      }
    }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    return near;
  }

  /// Can every face of beta take one of the `near` labels? If not, emptying
  /// beta needs a label not in use, whose cost cancels what removing beta
  /// saves; such trials are skipped (scorpion: most of its small labels).
  bool coverable(int beta, const std::vector<int>& near) const {
    const ModelLabel& B = model->labels[beta];
    for (int i = 0; i < B.size; ++i) {
      const int f = B.faces[i];
      if (labels[f] != beta) continue;
      bool ok = false;
      for (auto it = near.begin(); it != near.end() && !ok; ++it) {
        const ModelLabel& L = model->labels[*it];
        const int e = entryOf(L, f);
        ok = e >= 0 && LabelingModel::entryAllowed(L.flags[e], mask[f]);
      }
      if (!ok) return false;
    }
    return true;
  }

  static constexpr int kTrialCycles = 3;  // passes over the neighbouring labels per removal trial

  /// One label-removal move: empty `beta`, let expansions (without beta)
  /// settle, keep the result if the energy fell, else restore.
  bool tryRemoveLabel(int beta, const Progress& progress) {
    const std::vector<int> saved = labels;
    const Energy before = energy;
    const std::vector<int> near = neighbourLabels(beta);
    if (!coverable(beta, near)) return false;  // a face would need a new label: the move cannot win
    ++stepIndex;
    disabled[beta] = 1;
    ++stats.labelRemovalsTried;
    bool better = false;
    try {
      if (evacuate(beta)) {
        // Only the labels next to beta's region compete for its faces: a
        // trial must cost a few expansions, not a pass over every label (or
        // every label in use: scorpion has 73), and a label not in use would
        // have to pay its cost anyway. The final pass in removeLabels() brings
        // every label back in.
        for (int cycle = 0; cycle < kTrialCycles; ++cycle) {
          bool improved = false;
          for (const int alpha : near) {
            progress.checkCancel();
            ExpansionStep r;
            tryExpansion(alpha, r);
            improved = improved || r.improved;
          }
          if (!improved) break;
        }
        better = energy.hard < before.hard || (energy.hard == before.hard && energy.finite() < before.finite() - eps);
      }
    } catch (...) {
      disabled[beta] = 0;
      restoreLabeling(saved);  // a cancelled trial leaves the labeling as it found it
      throw;
    }
    disabled[beta] = 0;
    if (better) {
      ++stats.labelRemovals;
      return true;
    }
    restoreLabeling(saved);
    return false;
  }

  void restoreLabeling(const std::vector<int>& saved) {
    moveFacesTo(saved);
    refreshEnergy();
  }

  /// Moves every face whose label differs from `target` (moveFace keeps the caches current).
  void moveFacesTo(const std::vector<int>& target) {
    ++stepIndex;
    for (int f = 0; f < model->numFaces; ++f)
      if (labels[f] != target[f]) moveFace(f, target[f]);
  }

  std::vector<int> labelsBySize() const {
    std::vector<int> candidates = used;
    std::sort(candidates.begin(), candidates.end(),
              [&](int a, int b) { return count[a] != count[b] ? count[a] < count[b] : a < b; });
    return candidates;
  }

  /// A second solver on the same model and labeling, for the trials removeLabels runs beside its own.
  std::unique_ptr<Impl> trialPartner() const {
    auto partner = std::make_unique<Impl>(model, options);
    partner->problem = problem;
    partner->mask = mask;
    partner->updateScale();
    partner->order = order;
    partner->labels = labels;
    partner->finishLabeling();
    return partner;
  }

  /// Takes the labeling of `o`, a solver on the same model, mask and label
  /// order, with everything an expansion's skip tests and graph read (stamps,
  /// block sums, the order of `used`), so that both make the same moves from here.
  void takeStateOf(const Impl& o) {
    moveFacesTo(o.labels);
    energy = o.energy;
    used = o.used;
    usedPos = o.usedPos;
    blockHard = o.blockHard;
    blockSeam = o.blockSeam;
    blockStamp = o.blockStamp;
    lastTried = o.lastTried;
    dropStamp = o.dropStamp;
    stepIndex = o.stepIndex;
  }

  /// Adds what a partner's trial counted (`after` - `before`) to this solver's
  /// stats: every count a trial can change (not cycles, nor labelsDominated).
  void addTrialStats(const ExpansionStats& before, const ExpansionStats& after) {
    using S = ExpansionStats;
    for (int64_t S::*count : {&S::expansionsRun, &S::expansionsSkipped, &S::graphNodes, &S::graphEdges,
                              &S::skippedUnchanged, &S::skippedBound, &S::skippedPinBound, &S::skippedDominated,
                              &S::improvements, &S::localExpansions, &S::labelRemovalsTried, &S::labelRemovals})
      stats.*count += after.*count - before.*count;
  }

  /// Label-removal moves over the labels in use, smallest first, until a pass
  /// removes none. An expansion lowers a label's cost only when all of its
  /// faces switch to one alpha; a label whose faces would go to several
  /// neighbours survives every expansion. This move tests exactly that.
  ///
  /// Nearly every trial fails (skull 100k: 7 of 138) and a failed trial
  /// leaves the labeling as it found it, so with a second core the next
  /// trial runs at the same time on a partner solver holding the same
  /// labeling. Its result is used only where running the trials in turn
  /// would have reached it: when the first fails and the budget still
  /// allows the second. When the first succeeds the second is run again on
  /// the new labeling. So the trials taken, and the result, are those of one
  /// trial at a time (a test compares with an arena of one thread).
  int removeLabels(const Progress& progress, int64_t maxExpansions) {
    if (!initialized) initialize(1, StartLabeling::kSeamFreeFirst);
    const int64_t before = stats.labelRemovals;
    const int64_t stop = maxExpansions < 0 ? std::numeric_limits<int64_t>::max() : stats.expansionsRun + maxExpansions;
    const auto eligible = [&](int beta) { return count[beta] > 0 && used.size() > 1 && stats.expansionsRun < stop; };
    const bool paired = tbb::this_task_arena::max_concurrency() >= 2;
    std::unique_ptr<Impl> partner;  // made on first use
    bool any = false;
    for (int pass = 0; pass < 4; ++pass) {
      bool removed = false;
      const std::vector<int> candidates = labelsBySize();
      for (size_t i = 0; i < candidates.size();) {
        // Trials can take seconds each on large meshes: say how far the pass is.
        progress.report("label removal", double(i) / double(candidates.size()));
        const int a = candidates[i];
        if (!eligible(a)) {
          ++i;
          continue;
        }
        size_t j = i + 1;  // the next trial if a's fails (the labels in between are empty then too)
        while (j < candidates.size() && count[candidates[j]] == 0) ++j;
        if (!paired || j == candidates.size()) {
          removed = tryRemoveLabel(a, progress) || removed;
          ++i;
          continue;
        }
        if (!partner) partner = trialPartner();
        partner->takeStateOf(*this);
        const int b = candidates[j];
        const ExpansionStats partnerBefore = partner->stats;
        bool removedA = false, removedB = false;
        tbb::parallel_invoke([&] { removedA = tryRemoveLabel(a, progress); },
                             [&] { removedB = partner->tryRemoveLabel(b, progress); });
        if (removedA) {  // b's trial ran on the old labeling: it is tried again next
          removed = true;
          ++i;
          continue;
        }
        i = j + 1;
        if (!eligible(b)) continue;  // a's trial used up the budget: b would not have run
        addTrialStats(partnerBefore, partner->stats);
        if (removedB) {
          takeStateOf(*partner);
          removed = true;
        }
      }
      any = any || removed;
      if (!removed) break;
    }
    if (any) {
      sinceImprovement = 0;
      converge(progress, false);
    }
    progress.report("label removal", 1.0);
    refreshEnergy();
    return static_cast<int>(stats.labelRemovals - before);
  }

  /// Eq. 7: a face flagged under its label (flipped or occluded there, or
  /// painted no-seam) may not lie on a seam. Moves every such face that does
  /// to a label under which it may: a neighbour's label if one contains it
  /// seam-free (no new label, the seam moves by one face), else the first such
  /// label in the order. A moved face never needs to move again, but it can put
  /// a flagged neighbour on a seam, which is queued in turn, so this ends after
  /// at most one move per face. Faces without any seam-free label stay; the
  /// search must clear those (and C3's terms, which moving a face alone need not fix).
  int64_t moveOffForbiddenSeams() {
    if (!initialized) return 0;
    const int nf = model->numFaces;
    std::vector<int> next = labels;
    std::vector<char> flagged(noSeam.begin(), noSeam.end());
    const auto neighbour = [&](int f, int k) { return other(model->edges[model->adjEdge[k]], f); };
    const auto onSeam = [&](int f) {
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k)
        if (next[neighbour(f, k)] != next[f]) return true;
      return false;
    };
    const auto seamFreeIn = [&](int l, int f) {
      if (!searched(l)) return false;
      const ModelLabel& L = model->labels[l];
      const int i = entryOf(L, f);
      return i >= 0 && LabelingModel::entryAllowed(L.flags[i], mask[f]) &&
             !LabelingModel::entryNoSeam(L.flags[i], mask[f]);
    };
    std::vector<int> queue;
    std::vector<char> queued(nf, 0);
    const auto enqueueNeighbours = [&](int f) {
      for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1]; ++k) {
        const int g = neighbour(f, k);
        if (flagged[g] && !queued[g] && next[g] != next[f]) queued[g] = 1, queue.push_back(g);
      }
    };
    for (int f = 0; f < nf; ++f)
      if (flagged[f] && onSeam(f)) queued[f] = 1, queue.push_back(f);
    int64_t moved = 0;
    std::vector<char> pending(nf, 0);
    while (!queue.empty()) {
      std::vector<int> farther;  // no neighbour's label takes them seam-free
      for (size_t q = 0; q < queue.size(); ++q) {  // grows while it is read
        const int f = queue[q];
        queued[f] = 0;
        if (!flagged[f] || !onSeam(f)) continue;
        int to = -1;
        for (int k = model->adjOffset[f]; k < model->adjOffset[f + 1] && to < 0; ++k) {
          const int l = next[neighbour(f, k)];
          if (l != next[f] && seamFreeIn(l, f)) to = l;
        }
        if (to < 0) {
          if (!pending[f]) pending[f] = 1, farther.push_back(f);
          continue;
        }
        next[f] = to;
        flagged[f] = 0;
        ++moved;
        enqueueNeighbours(f);
      }
      queue.clear();
      if (farther.empty()) break;
      // One pass over the labels' entries for all of them, as the seam-free start makes.
      assignInOrder(next, pending, static_cast<int>(farther.size()), mask, /*seamFreeOnly=*/true);
      for (const int f : farther) {
        if (pending[f]) continue;  // no seam-free label at all: it stays (and stays pending, never retried)
        flagged[f] = 0;
        ++moved;
        enqueueNeighbours(f);
      }
    }
    if (moved == 0) return 0;
    labels = std::move(next);
    finishLabeling();
    return moved;
  }

  std::vector<int> violatingFaces() const {
    std::vector<int> faces;
    if (!initialized) return faces;
    for (const SeamEdge& e : model->edges)
      if (currentCost(e) == kHard) faces.insert(faces.end(), {e.f, e.g});
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    return faces;
  }
};

AlphaExpansionSolver::AlphaExpansionSolver(const SegmentationProblem& problem, const AlphaExpansionOptions& options)
    : AlphaExpansionSolver(prepare(problem), options) {}
AlphaExpansionSolver::AlphaExpansionSolver(const MrfProblem& problem, const AlphaExpansionOptions& options)
    : AlphaExpansionSolver(prepare(problem), options) {}
AlphaExpansionSolver::AlphaExpansionSolver(std::shared_ptr<const Model> model, const AlphaExpansionOptions& options)
    : impl_(std::make_unique<Impl>(std::move(model), options)) {}
AlphaExpansionSolver::~AlphaExpansionSolver() = default;

std::shared_ptr<const LabelingModel> AlphaExpansionSolver::prepare(const SegmentationProblem& problem,
                                                                   const Progress& progress) {
  return LabelingModel::fromSegmentation(problem, true, progress);
}
std::shared_ptr<const LabelingModel> AlphaExpansionSolver::prepare(const MrfProblem& problem,
                                                                   const Progress& progress) {
  return LabelingModel::fromMrf(problem, true, progress);
}

void AlphaExpansionSolver::initializeRandom(uint64_t seed, StartLabeling start) { impl_->initialize(seed, start); }

void AlphaExpansionSolver::setLabeling(const std::vector<int>& labels, uint64_t seed) {
  Impl& s = *impl_;
  const int nl = s.numLabels();
  if (static_cast<int>(labels.size()) != s.model->numFaces)
    throw InputError("labeling has " + std::to_string(labels.size()) + " entries for " +
                     std::to_string(s.model->numFaces) + " faces");
  for (int f = 0; f < s.model->numFaces; ++f)
    if (labels[f] < 0 || labels[f] >= nl || entryOf(s.model->labels[labels[f]], f) < 0)
      throw InputError("labeling: face " + std::to_string(f) + " is not in its label's candidate set (label " +
                       std::to_string(labels[f]) + ")");
  s.order = randomPermutation(nl, seed);
  std::vector<int> next = labels;
  s.repair(next, s.mask);
  s.labels = std::move(next);
  s.finishLabeling();
}

ExpansionStep AlphaExpansionSolver::step() { return impl_->step(); }
void AlphaExpansionSolver::run(const Progress& progress, int64_t maxExpansions) { impl_->run(progress, maxExpansions); }
std::vector<int> AlphaExpansionSolver::labelsBySize() const { return impl_->labelsBySize(); }

bool AlphaExpansionSolver::tryRemoveLabel(int label, const Progress& progress) {
  Impl& s = *impl_;
  if (!s.initialized) s.initialize(1, StartLabeling::kSeamFreeFirst);
  if (label < 0 || label >= s.numLabels() || s.count[label] == 0 || s.used.size() < 2) return false;
  if (!s.tryRemoveLabel(label, progress)) return false;
  s.sinceImprovement = 0;  // the labeling moved: step() owes a full pass before it may report convergence
  s.refreshEnergy();
  return true;
}

int AlphaExpansionSolver::removeLabels(const Progress& progress, int64_t maxExpansions) {
  return impl_->removeLabels(progress, maxExpansions);
}

void AlphaExpansionSolver::setConstraints(const UserConstraints& constraints) {
  Impl& s = *impl_;
  std::vector<uint8_t> masks = s.model->faceMasks(constraints);
  if (!s.initialized) {
    s.mask = std::move(masks);
    s.problem.constraints = constraints;
    return;
  }
  std::vector<int> next = s.labels;
  s.repair(next, masks);  // throws before anything changed
  std::vector<int> changed;
  for (int f = 0; f < s.model->numFaces; ++f)
    if (masks[f] != s.mask[f] || next[f] != s.labels[f]) changed.push_back(f);
  s.problem.constraints = constraints;
  s.applyConstraintEdit(changed, next, std::move(masks));
}

bool AlphaExpansionSolver::settling() const { return impl_->queuedPos < impl_->queued.size(); }

void AlphaExpansionSolver::setLambda(double lambda) {
  if (!(lambda >= 0.0)) throw InputError("lambda must be >= 0 (got " + std::to_string(lambda) + ")");
  Impl& s = *impl_;
  s.problem.lambda = lambda;
  s.updateScale();
  if (s.initialized) s.applyLambdaEdit();
}

const std::vector<int>& AlphaExpansionSolver::labels() const { return impl_->labels; }
const std::vector<int>& AlphaExpansionSolver::labelOrder() const { return impl_->order; }
Energy AlphaExpansionSolver::energy() const { return impl_->energy; }
const ExpansionStats& AlphaExpansionSolver::stats() const { return impl_->stats; }
const SegmentationProblem& AlphaExpansionSolver::problem() const { return impl_->problem; }
std::vector<int> AlphaExpansionSolver::violatingFaces() const { return impl_->violatingFaces(); }
int64_t AlphaExpansionSolver::moveOffForbiddenSeams() { return impl_->moveOffForbiddenSeams(); }

Energy evaluateEnergy(const SegmentationProblem& problem, const std::vector<int>& labels) {
  const auto model = LabelingModel::fromSegmentation(problem, false);
  return model->evaluate(model->faceMasks(problem.constraints), problem.lambda, problem.shell, labels);
}

SegmentResult segment(const SegmentationProblem& problem, const SegmentOptions& options, const Progress& progress) {
  return segment(AlphaExpansionSolver::prepare(problem, progress), options, progress);
}

std::vector<SegmentResult> segmentRestarts(const std::shared_ptr<const AlphaExpansionSolver::Model>& model,
                                           const SegmentOptions& options, const Progress& progress) {
  const int restarts = std::max(1, options.restarts);
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = std::min(restarts, options.threads > 0 ? options.threads : hw);
  std::vector<SegmentResult> results(restarts);
  std::vector<std::exception_ptr> errors(restarts);
  std::atomic<int> next{0}, done{0};
  Progress inner;  // with several restarts, progress is reported per finished restart
  inner.cancel = progress.cancel;
  const Progress& runProgress = restarts == 1 ? progress : inner;
  const auto work = [&] {
    for (int r; (r = next++) < restarts;) {
      try {
        // With restarts on every core, each runs in an arena of one thread:
        // no expansions solved ahead (runExpansion), no nested parallel loops.
        tbb::task_arena arena(threads > 1 ? 1 : tbb::task_arena::automatic);
        arena.execute([&] {
          AlphaExpansionSolver solver(model, options.expansion);
          const StartLabeling start = r % 2 == 0 ? StartLabeling::kSeamFreeFirst : StartLabeling::kFirstInOrder;
          solver.initializeRandom(splitmix64(options.seed + splitmix64(static_cast<uint64_t>(r) + 1)), start);
          solver.run(runProgress);
          results[r] = {solver.labels(), solver.energy(), r, solver.stats()};
        });
      } catch (...) {
        errors[r] = std::current_exception();
      }
      if (restarts > 1) progress.report("segmentation", double(++done) / restarts);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  // Stable on equal energies: ties keep the lower restart index.
  std::stable_sort(results.begin(), results.end(),
                   [](const SegmentResult& a, const SegmentResult& b) { return a.energy < b.energy; });
  return results;
}

SegmentResult finishRestart(const std::shared_ptr<const AlphaExpansionSolver::Model>& model,
                            const SegmentResult& restart, const SegmentOptions& options, const Progress& progress) {
  if (!options.removeLabels) return restart;
  // Label removal on one restart only: it costs a few expansions per label in
  // use, and a restart that loses by a label would rarely win by removing one.
  AlphaExpansionSolver solver(model, options.expansion);
  const uint64_t r = static_cast<uint64_t>(restart.bestRestart);
  solver.setLabeling(restart.labels, splitmix64(options.seed + splitmix64(r + 1)));
  solver.run(progress);
  // At most as many expansions again as the restart's search ran: removal
  // trials next to hard terms cut whole large sets (scorpion: 85 s unbounded).
  solver.removeLabels(progress, std::max<int64_t>(256, restart.stats.expansionsRun));
  ExpansionStats stats = restart.stats;
  stats.labelRemovalsTried = solver.stats().labelRemovalsTried;
  stats.labelRemovals = solver.stats().labelRemovals;
  return {solver.labels(), solver.energy(), restart.bestRestart, stats};
}

SegmentResult segment(const std::shared_ptr<const AlphaExpansionSolver::Model>& model, const SegmentOptions& options,
                      const Progress& progress) {
  return finishRestart(model, segmentRestarts(model, options, progress).front(), options, progress);
}

}  // namespace parting
