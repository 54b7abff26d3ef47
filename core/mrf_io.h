// The labeling problem of Sec 5 (Eq. 5-8) as a Markov random field without the
// mesh: in memory as the compact LabelingModel the alpha-expansion solver works
// on, and on disk as a self-contained text file, so a problem can be dumped by
// the pipeline and solved again without the mesh or the candidate-set stage
// (`bench --mrf`, bug reports).
//
// Format "parting-mrf 1" (ASCII, one record per line, fields separated by
// single spaces, reals written with %.17g so that they read back exactly):
//   parting-mrf 1
//   lambda L                 Eq. 5: cost per used label, multiplied by each label's weight
//   labels N                 followed by N lines, label i on line i:
//   dx dy dz w               unit fabrication direction d(L_i) and weight w (label cost = L * w; 1 from a mesh)
//   faces F                  followed by F lines, face f on line f:
//   k l1 s1 l2 s2 ... lk sk  the k labels face f may take (ascending), each with its no-seam flag:
//                            s = 1 if an edge of f may not be a seam under that label (flipped or
//                            occluded in the set, Eq. 7, or user no-seam, Sec 5.3). Labels a face may
//                            not take (no-deform, Sec 5.3; a set's no-seam face on the mesh boundary)
//                            are already left out.
//   edges E                  followed by E lines, one per interior edge (boundary edges omitted):
//   f g len tfx tfy tfz tgx tgy tgz   the two faces, the edge length (the seam cost, Eq. 7) and the
//                            Eq. 2 tangents of the edge in f and in g (see SeamEdge)
//   shell 0|1                enforce Eq. 4 on seam edges
// The energy is Eq. 5 with V_fg(a, b) = 0 if a == b; "infinite" if s(f, a) or
// s(g, b) or (shell and (d_b . t_f < 0 or d_a . t_g < 0)); else len.
#pragma once

#include "core/alpha_expansion.h"
#include "core/face_sets.h"
#include "core/progress.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace parting {

/// Per-face bits of LabelingModel::faceMasks.
enum FaceMaskBit : uint8_t {
  kMaskNoDeform = 1,    ///< user no-deform (Sec 5.3): only labels under which the face is not kFlipped
  kMaskBoundary = 2,    ///< the face has a mesh-boundary edge: no label under which it is no-seam
  kMaskUserNoSeam = 4,  ///< user no-seam (Sec 5.3): no edge of the face may be a seam
};

/// Eq. 7's cases for one edge and two labels.
enum PairCost : int { kSame = 0, kSeam = 1, kHard = 2 };

/// The compact problem: per label its direction, cost weight and faces with
/// flags (pointing into the candidate sets or MrfProblem, never copied: ~1e8
/// entries at 400k faces); per interior edge its faces, length and Eq. 2
/// tangents; plus an adjacency and "blocks" of ~256 edge-connected faces used
/// by the solver's O(#blocks) skip tests. Immutable once built, so several
/// solvers (restarts) share one. The sets / MrfProblem must outlive it.
struct LabelingModel {
  struct Label {
    Vec3 direction = Vec3::UnitZ();  ///< d(L_l), unit
    double weight = 1.0;             ///< label cost = lambda * weight (Eq. 5)
    const int* faces = nullptr;      ///< ascending faces of L_l
    const uint8_t* flags = nullptr;  ///< per entry: SetFaceFlag bits (non-zero = no-seam, Eq. 7)
    int size = 0;                    ///< entries
  };
  SegmentationProblem base;             ///< what a new solver starts from (no mesh for an MRF)
  int numFaces = 0;
  std::vector<Label> labels;
  std::vector<SeamEdge> edges;          ///< interior edges
  std::vector<int> adjOffset, adjEdge;  ///< CSR: the interior edges of each face, in edge order
  std::vector<int> adjFace;             ///< per adjEdge slot: the face across that edge
  std::vector<double> adjLength;        ///< per adjEdge slot: that edge's length (the solver's hot loops
                                        ///< read these instead of the whole SeamEdge)
  std::vector<uint8_t> boundary;        ///< per face: 1 if it has a mesh-boundary edge
  SeamCost seamCost = SeamCost::Length; ///< the problem's finite pairwise term (Eq. 7 or Eq. 18)
  double totalLength = 0.0;             ///< sum of interior edge lengths
  double totalWeight = 0.0;             ///< sum of label weights
  int maxLabelSize = 0;                 ///< largest |L_l|
  std::vector<int> faceBlock;           ///< per face: its block
  int numBlocks = 0, blockWords = 0;    ///< blocks and 64-bit words of a block bit set
  std::vector<int> labelBlockOffset, labelBlocks;  ///< CSR: the blocks holding a face of L_l, ascending
  std::vector<uint64_t> labelBlockBits;            ///< #labels x blockWords: the same as bit sets
  std::vector<uint8_t> dominated;       ///< per label: 1 if another label can replace it at no cost
                                        ///< (core/label_dominance.h); empty without solver data

  /// Validates (InputError naming the set / edge) and builds; the solver's
  /// data (blocks, dominated labels) only if asked.
  static std::shared_ptr<LabelingModel> fromSegmentation(const SegmentationProblem& problem, bool withBlocks = true,
                                                         const Progress& progress = {});
  static std::shared_ptr<LabelingModel> fromMrf(const MrfProblem& problem, bool withBlocks = true,
                                                const Progress& progress = {});

  /// Per-face FaceMaskBit masks for the given user constraints (empty masks = none).
  std::vector<uint8_t> faceMasks(const UserConstraints& constraints) const;
  /// May a face with `mask` take the label of a set entry with `flag`?
  static bool entryAllowed(uint8_t flag, uint8_t mask) {
    if ((flag & kFlipped) && (mask & kMaskNoDeform)) return false;  // Sec 5.3: no-deform keeps (C1)
    return !(flag != 0 && (mask & kMaskBoundary));                  // its boundary edge bounds C_i: (C2)
  }
  /// Eq. 7: may no edge of the face be a seam under that entry's label?
  static bool entryNoSeam(uint8_t flag, uint8_t mask) { return flag != 0 || (mask & kMaskUserNoSeam); }
  /// Eq. 7 without the shell constraint: it reads only the two labels and flags.
  static PairCost flagCost(int la, bool sa, int lb, bool sb) {
    if (la == lb) return kSame;
    return sa || sb ? kHard : kSeam;
  }
  /// Eq. 7 for edge e with label la (no-seam sa) on e.f and lb (no-seam sb) on e.g.
  PairCost pairCost(const SeamEdge& e, int la, bool sa, int lb, bool sb, bool shell) const {
    const PairCost c = flagCost(la, sa, lb, sb);
    if (c != kSeam || !shell) return c;
    // Eq. 4: each side's tangent against the *other* side's direction.
    if (labels[lb].direction.dot(e.tf) < 0.0 || labels[la].direction.dot(e.tg) < 0.0) return kHard;
    return kSeam;
  }
  /// The finite cost of a seam on e between la (on e.f) and lb (on e.g), la != lb.
  double seamValue(const SeamEdge& e, int la, int lb) const {
    if (seamCost == SeamCost::Length) return e.length;
    const double a = labels[la].direction.dot(e.along), b = labels[lb].direction.dot(e.along);
    return e.length * (kPlanarSeamBias + a * a + b * b);  // Eq. 18, see kPlanarSeamBias
  }
  /// The largest seamValue(e, ., .) over all label pairs: bounds a move's change.
  double maxSeamValue(const SeamEdge& e) const {
    return seamCost == SeamCost::Length ? e.length : e.length * (kPlanarSeamBias + 2.0);
  }
  /// Eq. 5 from scratch. A face whose label does not contain it or is not
  /// allowed for it counts one hard (Eq. 6) term and is treated as no-seam.
  /// Throws InputError for a wrong size or a label out of range.
  Energy evaluate(const std::vector<uint8_t>& masks, double lambda, bool shell, const std::vector<int>& labeling) const;
};

/// A labeling problem read from an MRF file. Per label, `labels[i].faces` lists
/// the faces that may take it (ascending) and `flags` marks entries with s = 1
/// as kOccluded; `direction` is d(L_i). Solved by AlphaExpansionSolver(MrfProblem)
/// or segmentMrf, which treat it exactly like the SegmentationProblem it came from.
struct MrfProblem {
  double lambda = 1000.0;             ///< Eq. 5: cost per used label (times the label's weight)
  bool shell = true;                  ///< enforce Eq. 4
  int numFaces = 0;                   ///< #F
  std::vector<CandidateSet> labels;   ///< per label: direction, allowed faces, no-seam flags (area unused)
  std::vector<double> weights;        ///< per label: weight w of its cost lambda * w
  std::vector<SeamEdge> edges;        ///< interior edges
};

/// Writes `problem` in the format above (atomically: temporary name, then rename).
/// Throws InputError naming the file if it cannot be written.
void writeMrf(const std::string& path, const SegmentationProblem& problem);
/// Writes an MrfProblem back in the same format.
void writeMrf(const std::string& path, const MrfProblem& problem);
/// Reads an MRF file; throws InputError("path: line N: problem") on malformed content.
MrfProblem readMrf(const std::string& path);

/// Eq. 5 for a labeling of an MRF problem, from scratch (the reference for tests).
Energy evaluateEnergy(const MrfProblem& problem, const std::vector<int>& labels);
/// `segment()` on an MRF problem: same restarts, seeds and result as for the
/// SegmentationProblem the file was written from.
SegmentResult segmentMrf(const MrfProblem& problem, const SegmentOptions& options = {}, const Progress& progress = {});

}  // namespace parting
