// Dominated labels (core/label_dominance.h): the definition on a hand-made
// problem, and on random small problems that leaving them out keeps the
// optimum, found by enumerating every labeling.
#include "core/label_dominance.h"

#include "core/alpha_expansion.h"
#include "core/errors.h"
#include "core/mrf_io.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>

namespace parting {
namespace {

CandidateSet label(std::vector<int> faces, std::vector<uint8_t> flags) {
  CandidateSet s;
  s.faces = std::move(faces);
  s.flags = flags.empty() ? std::vector<uint8_t>(s.faces.size(), 0) : std::move(flags);
  return s;
}

/// A strip of `n` faces, face i next to face i+1.
std::vector<SeamEdge> strip(int n) {
  std::vector<SeamEdge> edges;
  for (int f = 0; f + 1 < n; ++f) {
    SeamEdge e;
    e.f = f;
    e.g = f + 1;
    e.length = 1.0 + 0.25 * f;
    edges.push_back(e);
  }
  return edges;
}

std::vector<uint8_t> dominatedOf(const MrfProblem& p) { return LabelingModel::fromMrf(p, true)->dominated; }

MrfProblem handMade() {
  MrfProblem p;
  p.lambda = 1.0;
  p.shell = false;
  p.numFaces = 8;
  p.edges = strip(8);
  const uint8_t O = kOccluded, F = kFlipped;
  p.labels = {
      label({0, 1, 2, 3, 4, 5}, {0, 0, 0, 0, 0, O}),  // 0: the big one
      label({0, 1, 2}, {}),                          // 1: inside 0, same flags
      label({4, 5}, {}),                             // 2: 0 forbids a seam on 5, 2 does not: stays
      label({4, 5}, {0, O}),                         // 3: inside 0 with 0's flag
      label({0, 1, 2}, {}),                          // 4: a copy of 1 (both inside 0)
      label({4, 5}, {}),                             // 5: a copy of 2: the lower index stays
      label({6, 7}, {O, 0}),                         // 6: 7 flips face 6, 6 only occludes it: stays
      label({5, 6, 7}, {0, F, 0}),                   // 7
      label({6, 7}, {F, 0}),                         // 8: inside 7, flipped where 7 is
      label({6, 7}, {F | O, O}),                     // 9: cheaper than 7 and 8: stays
  };
  p.weights = {1, 1, 1, 1, 1, 1, 1, 1, 1, 0.5};
  return p;
}

TEST(LabelDominance, FollowsTheDefinition) {
  const std::vector<uint8_t> d = dominatedOf(handMade());
  const std::vector<uint8_t> expected = {0, 1, 0, 1, 1, 1, 0, 0, 1, 0};
  EXPECT_EQ(d, expected);
}

TEST(LabelDominance, NothingIsDominatedWhenThePairwiseTermReadsDirections) {
  MrfProblem p = handMade();
  p.shell = true;  // Eq. 4 compares tangents with each label's own direction
  const std::vector<uint8_t> d = dominatedOf(p);
  EXPECT_EQ(std::count(d.begin(), d.end(), 1), 0);
  EXPECT_TRUE(LabelingModel::fromMrf(handMade(), false)->dominated.empty()) << "no solver data asked for";
}

TEST(LabelDominance, CanBeCancelled) {
  // The editor's worker prepares the solver on its own thread and must stop within 100 ms.
  const MrfProblem problem = handMade();  // the model points into it
  const auto model = LabelingModel::fromMrf(problem, false);
  std::atomic<bool> cancel{true};
  Progress progress;
  progress.cancel = &cancel;
  EXPECT_THROW(dominatedLabels(*model, progress), Cancelled);
  cancel = false;
  const std::vector<uint8_t> d = dominatedLabels(*model, progress);
  EXPECT_EQ(std::count(d.begin(), d.end(), 1), 5);
}

/// A random problem on a strip: two overlapping intervals that need a seam
/// between them, and labels nested in earlier ones, some dominated and some
/// almost (one flag or one face off).
MrfProblem randomProblem(std::mt19937& rng) {
  MrfProblem p;
  p.numFaces = 6;
  p.shell = false;
  p.lambda = std::uniform_real_distribution<double>(0.0, 3.0)(rng);
  p.edges = strip(p.numFaces);
  std::bernoulli_distribution coin(0.6), rare(0.25);
  const int split = std::uniform_int_distribution<int>(1, p.numFaces - 1)(rng);
  const int overlap = std::uniform_int_distribution<int>(0, 2)(rng);
  CandidateSet left, right;
  for (int f = 0; f < p.numFaces; ++f) {
    CandidateSet& side = f < split ? left : right;
    side.faces.push_back(f);
    side.flags.push_back(rare(rng) ? kOccluded : 0);
  }
  for (int f = split; f < std::min(p.numFaces, split + overlap); ++f) {  // left reaches into right
    left.faces.push_back(f);
    left.flags.push_back(rare(rng) ? kOccluded : 0);
  }
  p.labels = {left, right};
  while (p.labels.size() < 5) {
    const CandidateSet& parent = p.labels[std::uniform_int_distribution<size_t>(0, p.labels.size() - 1)(rng)];
    CandidateSet child;
    for (size_t i = 0; i < parent.faces.size(); ++i) {
      if (!coin(rng)) continue;
      child.faces.push_back(parent.faces[i]);
      uint8_t fl = parent.flags[i];
      if (rare(rng)) fl ^= rare(rng) ? kFlipped : kOccluded;  // sometimes gains a flag, sometimes loses one
      child.flags.push_back(fl);
    }
    if (!child.faces.empty()) p.labels.push_back(child);
  }
  for (size_t l = 0; l < p.labels.size(); ++l) p.weights.push_back(rare(rng) ? 0.5 : 1.0);
  return p;
}

/// The lowest energy over every labeling that uses no label marked in `skip`,
/// with per-face constraint masks (FaceMaskBit).
Energy bestLabeling(const MrfProblem& p, const std::vector<uint8_t>& masks, const std::vector<uint8_t>& skip) {
  const auto model = LabelingModel::fromMrf(p, false);
  std::vector<std::vector<int>> choices(p.numFaces);
  for (size_t l = 0; l < p.labels.size(); ++l)
    if (!skip[l])
      for (int f : p.labels[l].faces) choices[f].push_back(static_cast<int>(l));
  Energy best{std::numeric_limits<int64_t>::max(), 0.0, 0.0};
  std::vector<int> pick(p.numFaces, 0), labels(p.numFaces);
  for (;;) {
    for (int f = 0; f < p.numFaces; ++f) {
      if (choices[f].empty()) return best;
      labels[f] = choices[f][pick[f]];
    }
    const Energy e = model->evaluate(masks, p.lambda, p.shell, labels);
    if (e < best) best = e;
    int f = 0;
    while (f < p.numFaces && ++pick[f] == static_cast<int>(choices[f].size())) pick[f++] = 0;
    if (f == p.numFaces) return best;
  }
}

TEST(LabelDominance, LeavingDominatedLabelsOutKeepsTheOptimum) {
  // With no-deform faces (Sec 5.3: only labels where the face is not flipped)
  // and user no-seam faces, whose masks the dominance must respect too.
  std::mt19937 rng(7);
  std::bernoulli_distribution constrained(0.2);
  int dominatedSeen = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const MrfProblem p = randomProblem(rng);
    std::vector<uint8_t> masks(p.numFaces, 0);
    for (uint8_t& m : masks) m = (constrained(rng) ? kMaskNoDeform : 0) | (constrained(rng) ? kMaskUserNoSeam : 0);
    const std::vector<uint8_t> d = dominatedOf(p);
    dominatedSeen += static_cast<int>(std::count(d.begin(), d.end(), 1));
    const Energy all = bestLabeling(p, masks, std::vector<uint8_t>(p.labels.size(), 0));
    const Energy kept = bestLabeling(p, masks, d);
    EXPECT_EQ(kept.hard, all.hard) << "trial " << trial;
    EXPECT_NEAR(kept.finite(), all.finite(), 1e-12) << "trial " << trial;
  }
  EXPECT_GT(dominatedSeen, 50) << "the random problems exercise dominance";
}

TEST(LabelDominance, TheSolverNeitherStartsFromNorExpandsADominatedLabel) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const MrfProblem p = randomProblem(rng);
    const std::vector<uint8_t> d = dominatedOf(p);
    AlphaExpansionSolver solver(p);
    solver.initializeRandom(trial);
    for (int l : solver.labels()) EXPECT_FALSE(d[l]) << "trial " << trial << ": start uses dominated label " << l;
    solver.run();
    for (int l : solver.labels()) EXPECT_FALSE(d[l]) << "trial " << trial << ": result uses dominated label " << l;
    EXPECT_EQ(solver.stats().labelsDominated, std::count(d.begin(), d.end(), 1));
  }
}

}  // namespace
}  // namespace parting
