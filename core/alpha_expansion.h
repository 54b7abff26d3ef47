// Segmentation by alpha-expansion with label costs (Sec 5, Eq. 5-8; Boykov et
// al. 2001, Delong et al. 2012) on a Boykov-Kolmogorov max-flow.
//
// Energy (Eq. 5):  E = sum_f D_f(l_f) + sum_edges V_fg(l_f, l_g) + lambda * #labels used.
//  * D_f(l) = 0 if f in L_l, else "infinite" (Eq. 6). Faces only ever take labels
//    whose set contains them, so D is enforced structurally. A face marked
//    no-deform may only take l where it is not kFlipped (Sec 5.3). A face with a
//    mesh-boundary edge may not take l where it is no-seam (its boundary edge
//    would be part of the segment boundary, which (C2) needs clear).
//  * V_fg(a, b) = 0 if a == b; "infinite" if f is no-seam in L_a or g is
//    no-seam in L_b (flipped or occluded, Eq. 7), if f or g is user no-seam, or
//    with the shell constraint if Eq. 4 fails (d_b . t_f < 0 or d_a . t_g < 0);
//    otherwise the edge length.
//  "Infinite" is tracked exactly as a count of hard violations (Energy::hard),
//  and inside each graph cut as a finite constant K larger than any possible
//  change of the finite part, so that every expansion stays submodular.
#pragma once

#include "core/constraints.h"
#include "core/face_sets.h"
#include "core/mesh.h"
#include "core/mesh_topology.h"
#include "core/progress.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace parting {

/// The finite pairwise term of a seam edge between labels k != m.
enum class SeamCost {
  Length,  ///< Eq. 7: |e|, the seam length (height-field parts, Sec 5)
  Planar,  ///< Eq. 18 (support-free printing, Sec 8.5): |e| (kPlanarSeamBias + (d_k.u)^2 + (d_m.u)^2), u = e/|e|
};

/// Eq. 18 weighs (d.e)^2 with the raw edge vector e, which vanishes as the mesh
/// is refined and ignores seam length entirely; parting scales it by |e| (a
/// line integral, independent of the tessellation, in the same units as lambda
/// in Eq. 7) and adds this small multiple of the length so that among planar
/// seams the shorter one wins instead of any staircase of zero cost.
inline constexpr double kPlanarSeamBias = 0.1;

/// The labeling problem. Holds references: the mesh, topology and sets must
/// outlive any solver built on it.
struct SegmentationProblem {
  const TriMesh* mesh = nullptr;              ///< unit-cube mesh
  const MeshTopology* topology = nullptr;
  const std::vector<CandidateSet>* sets = nullptr;  ///< the labels
  UserConstraints constraints;                ///< may be empty
  double lambda = 1000.0;                     ///< Eq. 5: cost per used label
  bool shell = true;                          ///< enforce (C3) via Eq. 4
  SeamCost seamCost = SeamCost::Length;       ///< Eq. 7's length, or Eq. 18 for --process print
};

/// Energy split into the count of violated hard terms and the finite rest.
struct Energy {
  int64_t hard = 0;        ///< number of "infinite" terms present (0 for a valid labeling)
  double seam = 0.0;       ///< sum of the finite pairwise terms: the seam length (Eq. 7), or Eq. 18's cost
  double labelCost = 0.0;  ///< lambda * number of labels in use
  double finite() const { return seam + labelCost; }
  /// Lexicographic: fewer hard violations first, then lower finite energy.
  bool operator<(const Energy& o) const { return hard != o.hard ? hard < o.hard : finite() < o.finite(); }
};

/// How initializeRandom picks each face's first label from the label order.
/// Expansions never raise the energy, so where they start decides which hard
/// terms can ever go away: measured at 200 directions, starting from the first
/// label in order leaves 11 to 67 hard terms on fertility, scorpion, skull and
/// vaselion, where the seam-free start has none; on spot and nefertiti the
/// first-in-order start reaches one label fewer. `segment()` alternates.
enum class StartLabeling {
  kSeamFreeFirst,  ///< the first label under which the face may lie on a seam (no Eq. 7 flag), else the first allowed
  kFirstInOrder,   ///< the first allowed label, flagged or not: fewer, larger initial regions
};

struct AlphaExpansionOptions {
  int maxCycles = 50;          ///< upper bound on full passes over the labels
  bool skipHopeless = true;    ///< skip expansions whose gain bound cannot beat zero
  bool reduceGraph = true;     ///< cut only faces that may switch in an improving move (exact, see pinKeepers)
  bool skipDominated = true;   ///< never start from or expand a label another one can replace at no cost
                               ///< (core/label_dominance.h; exact for the optimum, the local search may differ)
  /// After a constraint edit (setConstraints), the labels in use around the
  /// changed faces first get expansions restricted to a neighbourhood of at
  /// least this many faces grown from them: a small cut answers a brush
  /// stroke at once, then the full expansions continue to a local minimum as
  /// before. 0 turns the local moves off.
  int localWindowFaces = 20000;
};

/// Outcome of one `step()` (one alpha-expansion).
struct ExpansionStep {
  int label = -1;             ///< the alpha that was tried
  bool skipped = false;       ///< proven unable to lower the energy, not solved
  bool improved = false;      ///< the labeling changed and the energy fell
  int changedFaces = 0;
  bool local = false;         ///< a move restricted to the faces around the last edit, not a full expansion
  bool cycleDone = false;     ///< this step ended a pass over all labels
  bool converged = false;     ///< a full pass changed nothing: local minimum
};

/// Work counters, for benchmarks and progress.
struct ExpansionStats {
  int64_t expansionsRun = 0, expansionsSkipped = 0, cycles = 0;
  int64_t graphNodes = 0, graphEdges = 0;  ///< summed over the expansions run (aux nodes/edges included)
  int64_t skippedUnchanged = 0;  ///< of expansionsSkipped: nothing near L_alpha changed since alpha last failed
  int64_t skippedBound = 0;      ///< of expansionsSkipped: the gain bound was <= 0
  int64_t skippedPinBound = 0;   ///< of skippedBound: the bound after the graph reduction, found without it
  int64_t skippedDominated = 0;  ///< of expansionsSkipped: another label replaces alpha at no cost
  int64_t labelsDominated = 0;   ///< labels the search leaves out (see AlphaExpansionOptions::skipDominated)
  int64_t improvements = 0;      ///< expansions that were accepted
  int64_t localExpansions = 0;   ///< moves restricted to an edit's neighbourhood (AlphaExpansionOptions::localWindowFaces)
  int64_t labelRemovalsTried = 0, labelRemovals = 0;  ///< label-removal moves tried / kept
};

/// One interior edge of the face graph with what Eq. 4 and Eq. 7 need. For the
/// edge as it runs in face f (edge k of f: F[f][k] -> F[f][(k+1)%3]),
/// tf = normalize(n_f x (v_k - v_k+1)) (Eq. 2): in f's plane, orthogonal to the
/// edge, pointing away from f; likewise tg for g.
struct SeamEdge {
  int f = -1, g = -1;        ///< the two faces
  double length = 0.0;       ///< |edge|: the finite seam cost of Eq. 7 (unit-cube units)
  Vec3 tf = Vec3::Zero();    ///< Eq. 2 tangent of the edge in f (zero for a degenerate f)
  Vec3 tg = Vec3::Zero();    ///< Eq. 2 tangent of the edge in g
  Vec3 along = Vec3::Zero(); ///< unit edge direction (Eq. 18; zero for a zero-length edge, or when read from an MRF file)
};

/// Interior edges in topology edge order (boundary edges never carry a seam cost).
std::vector<SeamEdge> seamEdges(const TriMesh& mesh, const MeshTopology& topology);

struct MrfProblem;     // core/mrf_io.h: the same labeling problem without a mesh, as read from a file
struct LabelingModel;  // core/mrf_io.h: the compact form the solver works on

/// Stateful solver: prepares reusable buffers once, then runs expansions one
/// at a time so that the editor's worker can publish after every step and
/// continue after an edit without restarting.
class AlphaExpansionSolver {
 public:
  AlphaExpansionSolver(const SegmentationProblem& problem, const AlphaExpansionOptions& options = {});
  /// Solver on a read MRF dump (core/mrf_io.h); `problem()` then has no mesh,
  /// topology or sets. The MrfProblem must outlive the solver.
  explicit AlphaExpansionSolver(const MrfProblem& problem, const AlphaExpansionOptions& options = {});

  /// The problem in the solver's compact form (per label: direction, cost, faces
  /// and flags; per interior edge: faces, length, tangents), prepared once and
  /// shared read-only by several solvers, e.g. the restarts of `segment()`.
  using Model = LabelingModel;
  /// Throws Cancelled if progress is cancelled (the dominance test can take a
  /// while where many large sets nearly nest).
  static std::shared_ptr<const Model> prepare(const SegmentationProblem& problem, const Progress& progress = {});
  static std::shared_ptr<const Model> prepare(const MrfProblem& problem, const Progress& progress = {});
  /// Solver on a prepared model; constraints, lambda and shell start as the model's problem had them.
  AlphaExpansionSolver(std::shared_ptr<const Model> model, const AlphaExpansionOptions& options = {});
  ~AlphaExpansionSolver();
  AlphaExpansionSolver(const AlphaExpansionSolver&) = delete;
  AlphaExpansionSolver& operator=(const AlphaExpansionSolver&) = delete;

  /// Random label order from `seed`; initial labeling: every face takes the first
  /// label in that order that contains it and is allowed for it (see
  /// StartLabeling). Unlike the paper's per-face random assignment (Sec 5.2)
  /// this starts from a few large coherent regions with few seams, so the first
  /// passes are not spent undoing noise; the label order, which the paper finds
  /// decisive, stays random. Throws InputError naming the face if a face has no
  /// allowed label at all.
  void initializeRandom(uint64_t seed, StartLabeling start = StartLabeling::kSeamFreeFirst);
  /// Starts from the given labeling (labels must contain their faces) and a label order from `seed`.
  void setLabeling(const std::vector<int>& labels, uint64_t seed);
  /// Moves every face that lies on a seam although its label forbids it there
  /// (Eq. 7: flipped or occluded in that set, or painted no-seam) to a label
  /// under which it may: a neighbour's if possible, else the first in the
  /// label order; repeated for the neighbours this puts on a seam. A start
  /// that has such hard terms (a labeling edited from outside, e.g. after the
  /// repair of core/set_repair) is often a local minimum that expansions never
  /// leave; after this only faces without any seam-free label (and C3's terms)
  /// can keep one. Returns the number of faces moved; the energy may rise.
  int64_t moveOffForbiddenSeams();
  /// One expansion on the next label of the current order.
  ExpansionStep step();
  /// Runs steps until converged or maxCycles, or until `maxExpansions`
  /// expansions have run in this call (< 0: no limit; for a search that is
  /// only worth continuing while it is cheaper than starting afresh). Throws
  /// Cancelled if progress is cancelled.
  void run(const Progress& progress = {}, int64_t maxExpansions = -1);
  /// Label-removal moves: for each label in use, smallest first, move its
  /// faces to neighbouring labels, let those labels re-expand, and keep
  /// the result if the energy fell, else restore; repeated while a pass
  /// removes one, then a full run. An expansion drops a label only when all of
  /// its faces switch to one alpha, so a label whose faces would go to several
  /// neighbours survives every expansion; this move tests exactly that.
  /// Stops starting trials once `maxExpansions` expansions have run in them
  /// (< 0: no limit). Returns the labels removed. Never raises the energy.
  /// With a second core the next trial runs beside the current one on a
  /// second solver; the result is that of one trial at a time.
  int removeLabels(const Progress& progress = {}, int64_t maxExpansions = -1);
  /// The labels in use, smallest (fewest faces) first: the order in which
  /// removeLabels tries them.
  std::vector<int> labelsBySize() const;
  /// One label-removal trial of removeLabels on `label`, for a caller that
  /// interleaves them with other work (the editor's worker): true if the label
  /// was removed (the energy fell); otherwise, and if the label is not in use
  /// or is the last one, the labeling is unchanged. When progress is cancelled
  /// during the trial, the labeling is restored before Cancelled propagates.
  bool tryRemoveLabel(int label, const Progress& progress = {});

  /// Incremental edits (Sec 5.3): the energy changes, the labeling is kept and
  /// later steps continue from it. setConstraints marks for re-examination the
  /// labels whose sets reach the faces whose constraints changed (the others'
  /// expansions would fail as they did before) and queues the local moves of
  /// AlphaExpansionOptions::localWindowFaces; setLambda changes every label's
  /// cost, so it marks every label, and tries the labels in use first.
  void setConstraints(const UserConstraints& constraints);
  void setLambda(double lambda);
  /// True while moves queued by the last edit have not all been tried: the
  /// caller may put other work (a feasibility check) after them.
  bool settling() const;

  const std::vector<int>& labels() const;
  /// The label order the expansions cycle through (set by initializeRandom / setLabeling),
  /// so that a reference solver can start from exactly the same state.
  const std::vector<int>& labelOrder() const;
  Energy energy() const;
  const ExpansionStats& stats() const;
  const SegmentationProblem& problem() const;

  /// Faces touching a hard violation in the current labeling (empty when valid).
  std::vector<int> violatingFaces() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Evaluates Eq. 5 for a labeling from scratch (reference for tests and checks).
Energy evaluateEnergy(const SegmentationProblem& problem, const std::vector<int>& labels);

struct SegmentOptions {
  AlphaExpansionOptions expansion;
  int restarts = 1;      ///< independent runs with random label orders; the lowest energy wins (Sec 5.2).
                         ///< Restart r starts kSeamFreeFirst for even r, kFirstInOrder for odd r
  uint64_t seed = 1;     ///< restart r uses its own stream derived from (seed, r)
  int threads = 0;       ///< restarts run in parallel; 0 = all cores
  bool removeLabels = true;  ///< label-removal moves (AlphaExpansionSolver::removeLabels) on the best restart.
                             ///< with a budget of as many expansions again as the search ran (200 directions:
                             ///< fertility 22 -> 20 labels, scorpion 73 -> 69; unbounded 22 -> 16 at 2.5x the time)
};

struct SegmentResult {
  std::vector<int> labels;   ///< per face: index into the candidate sets
  Energy energy;
  int bestRestart = 0;
  ExpansionStats stats;      ///< of the best restart
};

/// Runs `restarts` solvers (in parallel) and keeps the best by (energy, restart
/// index), so the result does not depend on scheduling; then label removal on
/// it (SegmentOptions::removeLabels). segmentRestarts + finishRestart.
SegmentResult segment(const SegmentationProblem& problem, const SegmentOptions& options = {},
                      const Progress& progress = {});
/// The same on a prepared model (its constraints, lambda and shell), e.g. to
/// share one preparation between several calls.
SegmentResult segment(const std::shared_ptr<const AlphaExpansionSolver::Model>& model,
                      const SegmentOptions& options = {}, const Progress& progress = {});

/// Every restart's result before label removal, best first by (energy,
/// restart index): for callers that judge the runners-up too (the pipeline
/// prefers one whose parts need no repair, core/pipeline.h).
std::vector<SegmentResult> segmentRestarts(const std::shared_ptr<const AlphaExpansionSolver::Model>& model,
                                           const SegmentOptions& options = {}, const Progress& progress = {});
/// One restart's result from segmentRestarts with label removal applied when
/// `options.removeLabels` (the same seed stream as its restart).
SegmentResult finishRestart(const std::shared_ptr<const AlphaExpansionSolver::Model>& model,
                            const SegmentResult& restart, const SegmentOptions& options = {},
                            const Progress& progress = {});

}  // namespace parting
