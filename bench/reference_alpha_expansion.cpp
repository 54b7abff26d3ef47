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
  bool allowed(int f, int l) const {
    const int fl = flags(f, l);
    if (fl < 0) return false;
    if ((fl & kFlipped) && userNoDeform(f)) return false;
    return !(fl != 0 && boundary[f]);
  }
  bool noSeam(int f, int l) const { return flags(f, l) != 0 || userNoSeam(f); }

  /// Eq. 7 with K for infinity: 0, the length, or K.
  double pairwise(const RefEdge& e, int a, int b) const {
    if (a == b) return 0.0;
    if (noSeam(e.f, a) || noSeam(e.g, b)) return K;
    const Vec3& da = (*p.sets)[a].direction;
    const Vec3& db = (*p.sets)[b].direction;
    if (p.shell && (db.dot(e.tf) < 0.0 || da.dot(e.tg) < 0.0)) return K;
    return e.length;
  }

  Energy energy(const std::vector<int>& labels) const {
    Energy E;
    std::vector<char> used(p.sets->size(), 0);
    for (size_t f = 0; f < labels.size(); ++f) {
      used[labels[f]] = 1;
      if (!allowed(static_cast<int>(f), labels[f])) ++E.hard;
    }
    for (const RefEdge& e : edges) {
      const double v = pairwise(e, labels[e.f], labels[e.g]);
      if (v == K) ++E.hard;
      else E.seam += v;
    }
    for (char u : used) E.labelCost += u ? p.lambda : 0.0;
    return E;
  }
};

/// The expansion move on alpha over a graph with every face as a node; faces
/// that cannot take alpha are pinned to "keep" by a prohibitive t-link.
std::vector<int> expansionMove(const RefProblem& rp, const std::vector<int>& labels, int alpha) {
  const int nf = static_cast<int>(labels.size());
  const int nl = static_cast<int>(rp.p.sets->size());
  const double pin = rp.K * (static_cast<double>(rp.edges.size()) + 2.0);
  std::vector<int> count(nl, 0);
  for (int l : labels) ++count[l];
  Graph g(nf + nl + 1, static_cast<int>(rp.edges.size()) + 2 * nf);
  g.add_node(nf + nl + 1);  // faces, one label-cost node per label, one for alpha
  std::vector<double> e0(nf + nl + 1, 0.0), e1(nf + nl + 1, 0.0);
  for (int f = 0; f < nf; ++f)
    if (labels[f] != alpha && !rp.allowed(f, alpha)) e1[f] += pin;
  for (const RefEdge& e : rp.edges) {
    const int a = labels[e.f], b = labels[e.g];
    const double A = rp.pairwise(e, a, b), B = rp.pairwise(e, a, alpha), C = rp.pairwise(e, alpha, b), D = 0.0;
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
  const int nl = static_cast<int>(problem.sets->size());
  std::vector<char> seen(nl, 0);
  for (int l : order)
    if (l < 0 || l >= nl || seen[l]++) throw InputError("reference alpha-expansion: label order is not a permutation");
  if (static_cast<int>(order.size()) != nl) throw InputError("reference alpha-expansion: label order is not a permutation");
  std::vector<int> labels = initialLabels(rp, order);
  Energy energy = rp.energy(labels);
  for (int cycle = 0; cycle < 50; ++cycle) {
    bool improved = false;
    for (int alpha : order) {
      std::vector<int> next = expansionMove(rp, labels, alpha);
      const Energy e = rp.energy(next);
      if (e.hard < energy.hard || (e.hard == energy.hard && e.finite() < energy.finite() - 1e-12 * rp.K)) {
        labels = std::move(next);
        energy = e;
        improved = true;
      }
    }
    if (!improved) break;
  }
  if (labelsOut) *labelsOut = labels;
  return energy;
}

}  // namespace parting::bench
