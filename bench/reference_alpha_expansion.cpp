#include "bench/reference_alpha_expansion.h"

#include "core/errors.h"

// The bench target gets maxflow's include directory from pkg-config; a test
// that compiles this file directly may not.
#if __has_include(<maxflow/graph.h>)
#include <maxflow/graph.h>
#else
#include <maxflow-3.0/maxflow/graph.h>
#endif

#include <algorithm>
#include <random>
#include <string>

namespace parting::bench {

namespace {

using Graph = maxflow::Graph<double, double, double>;

struct RefEdge {
  int f, g;
  double length;
  Vec3 tf, tg;  // Eq. 2 tangents in f and in g
};

/// Everything the energy needs, looked up the slow, obvious way.
struct RefProblem {
  const SegmentationProblem& p;
  std::vector<RefEdge> edges;
  std::vector<char> boundary;
  double K = 0.0;

  explicit RefProblem(const SegmentationProblem& problem) : p(problem) {
    const TriMesh& mesh = *p.mesh;
    const MeshTopology& topo = *p.topology;
    boundary.assign(mesh.numFaces(), 0);
    double total = 0.0;
    for (int e = 0; e < topo.numEdges(); ++e) {
      if (topo.isBoundaryEdge(e)) {
        boundary[topo.edgeFaces[e][0]] = 1;
        continue;
      }
      const int f = topo.edgeFaces[e][0], g = topo.edgeFaces[e][1];
      const Vec3 a = mesh.V[topo.edgeVertices[e][0]], b = mesh.V[topo.edgeVertices[e][1]];
      edges.push_back({f, g, (a - b).norm(), tangent(f, e), tangent(g, e)});
      total += edges.back().length;
    }
    K = 1.0 + 2.0 * (total + p.lambda * static_cast<double>(p.sets->size()));
  }

  Vec3 tangent(int f, int e) const {
    const TriMesh& mesh = *p.mesh;
    for (int k = 0; k < 3; ++k) {
      if (p.topology->faceEdges[f][k] != e) continue;
      const Vec3& a = mesh.V[mesh.F[f][k]];
      const Vec3& b = mesh.V[mesh.F[f][(k + 1) % 3]];
      const Vec3 n = (mesh.V[mesh.F[f][1]] - mesh.V[mesh.F[f][0]]).cross(mesh.V[mesh.F[f][2]] - mesh.V[mesh.F[f][0]]);
      const Vec3 t = n.cross(a - b);
      return t.norm() > 0.0 ? Vec3(t.normalized()) : Vec3::Zero();
    }
    return Vec3::Zero();
  }

  /// Flags of face f in set l, or -1 if the set does not contain it.
  int flags(int f, int l) const {
    const CandidateSet& s = (*p.sets)[l];
    const auto it = std::lower_bound(s.faces.begin(), s.faces.end(), f);
    return it != s.faces.end() && *it == f ? s.flags[it - s.faces.begin()] : -1;
  }
  bool userNoSeam(int f) const { return !p.constraints.noSeam.empty() && p.constraints.noSeam[f]; }
  bool userNoDeform(int f) const { return !p.constraints.noDeform.empty() && p.constraints.noDeform[f]; }
  /// Eq. 6 / Sec 5.3 for face f and a label under which its set flags are fl (-1: not in the set).
  bool allowedFlags(int f, int fl) const {
    if (fl < 0) return false;
    if ((fl & kFlipped) && userNoDeform(f)) return false;
    return !(fl != 0 && boundary[f]);
  }
  bool allowed(int f, int l) const { return allowedFlags(f, flags(f, l)); }
  bool noSeamFlags(int f, int fl) const { return fl != 0 || userNoSeam(f); }
  bool noSeam(int f, int l) const { return noSeamFlags(f, flags(f, l)); }

  /// Eq. 7 with K for infinity: 0, the length, or K; fa, fb are the set flags of
  /// e.f under a and of e.g under b.
  double pairwiseFlags(const RefEdge& e, int a, int fa, int b, int fb) const {
    if (a == b) return 0.0;
    if (noSeamFlags(e.f, fa) || noSeamFlags(e.g, fb)) return K;
    const Vec3& da = (*p.sets)[a].direction;
    const Vec3& db = (*p.sets)[b].direction;
    if (p.shell && (db.dot(e.tf) < 0.0 || da.dot(e.tg) < 0.0)) return K;
    return e.length;
  }
  double pairwise(const RefEdge& e, int a, int b) const {
    return pairwiseFlags(e, a, flags(e.f, a), b, flags(e.g, b));
  }

  /// Per face: its set flags under its label (-1 if its label's set lacks it).
  std::vector<int> flagsOf(const std::vector<int>& labels) const {
    std::vector<int> out(labels.size());
    for (size_t f = 0; f < labels.size(); ++f) out[f] = flags(static_cast<int>(f), labels[f]);
    return out;
  }

  /// Eq. 5 given each face's flags under its label (flagsOf).
  Energy energyWith(const std::vector<int>& labels, const std::vector<int>& fl) const {
    Energy E;
    std::vector<char> used(p.sets->size(), 0);
    for (size_t f = 0; f < labels.size(); ++f) {
      used[labels[f]] = 1;
      if (!allowedFlags(static_cast<int>(f), fl[f])) ++E.hard;
    }
    for (const RefEdge& e : edges) {
      const double v = pairwiseFlags(e, labels[e.f], fl[e.f], labels[e.g], fl[e.g]);
      if (v == K) ++E.hard;
      else E.seam += v;
    }
    for (char u : used) E.labelCost += u ? p.lambda : 0.0;
    return E;
  }
  Energy energy(const std::vector<int>& labels) const { return energyWith(labels, flagsOf(labels)); }
};

/// Flags of every face under label alpha (-1 outside L_alpha): one pass over the set.
std::vector<int> denseFlags(const RefProblem& rp, int nf, int alpha) {
  std::vector<int> out(nf, -1);
  const CandidateSet& s = (*rp.p.sets)[alpha];
  for (size_t i = 0; i < s.faces.size(); ++i) out[s.faces[i]] = s.flags[i];
  return out;
}

/// The expansion move on alpha over a graph with every face as a node; faces
/// that cannot take alpha are pinned to "keep" by a prohibitive t-link.
/// The move with each face's flags under its label (cur) and under alpha (alt) given.
std::vector<int> expansionMove(const RefProblem& rp, const std::vector<int>& labels, const std::vector<int>& cur,
                               const std::vector<int>& alt, int alpha) {
  const int nf = static_cast<int>(labels.size());
  const int nl = static_cast<int>(rp.p.sets->size());
  const double pin = rp.K * (static_cast<double>(rp.edges.size()) + 2.0);
  std::vector<int> count(nl, 0);
  for (int l : labels) ++count[l];
  Graph g(nf + nl + 1, static_cast<int>(rp.edges.size()) + 2 * nf);
  g.add_node(nf + nl + 1);  // faces, one label-cost node per label, one for alpha
  std::vector<double> e0(nf + nl + 1, 0.0), e1(nf + nl + 1, 0.0);
  for (int f = 0; f < nf; ++f)
    if (labels[f] != alpha && !rp.allowedFlags(f, alt[f])) e1[f] += pin;
  for (const RefEdge& e : rp.edges) {
    const int a = labels[e.f], b = labels[e.g];
    const double A = rp.pairwiseFlags(e, a, cur[e.f], b, cur[e.g]);
    const double B = rp.pairwiseFlags(e, a, cur[e.f], alpha, alt[e.g]);
    const double C = rp.pairwiseFlags(e, alpha, alt[e.f], b, cur[e.g]), D = 0.0;
    // E = A + (C - A) x_f + (D - C) x_g + (B + C - A - D)(1 - x_f) x_g
    e1[e.f] += C - A;
    e1[e.g] += D - C;
    const double w = B + C - A - D;
    if (w > 0.0) g.add_edge(e.f, e.g, w, 0.0);
  }
  // Label l vanishes only if every face labelled l switches (Delong et al.).
  for (int l = 0; l < nl; ++l)
    if (l != alpha && count[l] > 0) e1[nf + l] -= rp.p.lambda;
  for (int f = 0; f < nf; ++f)
    if (labels[f] != alpha) g.add_edge(f, nf + labels[f], rp.p.lambda, 0.0);
  if (count[alpha] == 0) {
    e1[nf + nl] += rp.p.lambda;
    for (int f = 0; f < nf; ++f) g.add_edge(nf + nl, f, rp.p.lambda, 0.0);
  }
  for (int i = 0; i < nf + nl + 1; ++i) {
    const double m = std::min(e0[i], e1[i]);
    g.add_tweights(i, e1[i] - m, e0[i] - m);
  }
  g.maxflow();
  std::vector<int> next = labels;
  for (int f = 0; f < nf; ++f)
    if (g.what_segment(f) == Graph::SINK) next[f] = alpha;
  return next;
}

[[maybe_unused]] std::vector<int> expansionMove(const RefProblem& rp, const std::vector<int>& labels, int alpha) {
  const int nf = static_cast<int>(labels.size());
  return expansionMove(rp, labels, rp.flagsOf(labels), denseFlags(rp, nf, alpha), alpha);
}

std::vector<int> initialLabels(const RefProblem& rp, const std::vector<int>& order) {
  const int nf = rp.p.mesh->numFaces();
  std::vector<int> labels(nf, -1);
  for (int f = 0; f < nf; ++f) {
    for (int l : order)
      if (rp.allowed(f, l)) {
        labels[f] = l;
        break;
      }
    if (labels[f] < 0) throw InputError("face " + std::to_string(f) + ": no candidate set allows it");
  }
  return labels;
}

void checkPermutation(const std::vector<int>& order, int nl) {
  std::vector<char> seen(nl, 0);
  for (int l : order)
    if (l < 0 || l >= nl || seen[l]++) throw InputError("reference alpha-expansion: label order is not a permutation");
  if (static_cast<int>(order.size()) != nl) throw InputError("reference alpha-expansion: label order is not a permutation");
}

Energy fullCycles(const RefProblem& rp, const std::vector<int>& order, std::vector<int> labels,
                  std::vector<int>* labelsOut) {
  std::vector<int> cur = rp.flagsOf(labels);
  Energy energy = rp.energyWith(labels, cur);
  const int nf = static_cast<int>(labels.size());
  for (int cycle = 0; cycle < 50; ++cycle) {
    bool improved = false;
    for (int alpha : order) {
      // Dense flag arrays instead of a search per lookup: still the whole
      // mesh's graph and a from-scratch energy for every expansion.
      const std::vector<int> alt = denseFlags(rp, nf, alpha);
      std::vector<int> next = expansionMove(rp, labels, cur, alt, alpha);
      std::vector<int> nextFlags = cur;
      for (int f = 0; f < nf; ++f)
        if (next[f] != labels[f]) nextFlags[f] = alt[f];
      const Energy e = rp.energyWith(next, nextFlags);
      if (e.hard < energy.hard || (e.hard == energy.hard && e.finite() < energy.finite() - 1e-12 * rp.K)) {
        labels = std::move(next);
        cur = std::move(nextFlags);
        energy = e;
        improved = true;
      }
    }
    if (!improved) break;
  }
  if (labelsOut) *labelsOut = labels;
  return energy;
}

}  // namespace

Energy referenceAlphaExpansion(const SegmentationProblem& problem, uint64_t seed, std::vector<int>* labelsOut) {
  const int nl = static_cast<int>(problem.sets->size());
  std::vector<int> order(nl);
  for (int l = 0; l < nl; ++l) order[l] = l;
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  return referenceAlphaExpansion(problem, order, labelsOut);
}

Energy referenceAlphaExpansion(const SegmentationProblem& problem, const std::vector<int>& order,
                               std::vector<int>* labelsOut) {
  const RefProblem rp(problem);
  checkPermutation(order, static_cast<int>(problem.sets->size()));
  return fullCycles(rp, order, initialLabels(rp, order), labelsOut);
}

Energy referenceAlphaExpansion(const SegmentationProblem& problem, const std::vector<int>& order,
                               const std::vector<int>& start, std::vector<int>* labelsOut) {
  const RefProblem rp(problem);
  const int nl = static_cast<int>(problem.sets->size());
  checkPermutation(order, nl);
  if (static_cast<int>(start.size()) != problem.mesh->numFaces())
    throw InputError("reference alpha-expansion: the start labeling does not match the mesh");
  for (int f = 0; f < problem.mesh->numFaces(); ++f)
    if (start[f] < 0 || start[f] >= nl || !rp.allowed(f, start[f]))
      throw InputError("reference alpha-expansion: face " + std::to_string(f) + " starts in a label that does not allow it");
  return fullCycles(rp, order, start, labelsOut);
}

}  // namespace parting::bench
