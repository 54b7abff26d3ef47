#include "core/label_dominance.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>

namespace parting {
namespace {

using Label = LabelingModel::Label;

constexpr int kProbes = 8;            // faces of a label looked up in a candidate dominator before the full test

/// First index in [from, size) of L whose face is >= f, by galloping: the
/// faces of a dominated label are visited in ascending order, so each search
/// starts where the last one ended and costs the log of the distance jumped.
int gallop(const Label& L, int from, int f) {
  int step = 1, hi = from;
  while (hi < L.size && L.faces[hi] < f) {
    from = hi + 1;
    hi += step;
    step *= 2;
  }
  return static_cast<int>(std::lower_bound(L.faces + from, L.faces + std::min(hi, L.size), f) - L.faces);
}

enum class Cover { kNo, kEquivalent, kStrict };

/// Can B replace A (see the header)? kEquivalent when A can replace B as well.
Cover covers(const Label& B, const Label& A) {
  if (B.size < A.size || B.weight > A.weight) return Cover::kNo;
  bool equivalent = B.size == A.size && B.weight == A.weight;
  for (int i = 0, j = 0; i < A.size; ++i, ++j) {
    j = gallop(B, j, A.faces[i]);
    if (j == B.size || B.faces[j] != A.faces[i]) return Cover::kNo;
    const uint8_t a = A.flags[i], b = B.flags[j];
    if ((b != 0 && a == 0) || ((b & kFlipped) && !(a & kFlipped))) return Cover::kNo;
    equivalent = equivalent && (a != 0) == (b != 0) && (a & kFlipped) == (b & kFlipped);
  }
  return equivalent ? Cover::kEquivalent : Cover::kStrict;
}

/// Is face f in label L?
bool holds(const Label& L, int f) { return std::binary_search(L.faces, L.faces + L.size, f); }

/// Per face: the number of labels holding it.
std::vector<int> labelsPerFace(const LabelingModel& m) {
  tbb::enumerable_thread_specific<std::vector<int>> local([&] { return std::vector<int>(m.numFaces, 0); });
  const int nl = static_cast<int>(m.labels.size());
  tbb::parallel_for(0, nl, [&](int l) {
    std::vector<int>& c = local.local();
    const Label& L = m.labels[l];
    for (int i = 0; i < L.size; ++i) ++c[L.faces[i]];
  });
  std::vector<int> count(m.numFaces, 0);
  for (const std::vector<int>& c : local)
    for (int f = 0; f < m.numFaces; ++f) count[f] += c[f];
  return count;
}

}  // namespace

std::vector<uint8_t> dominatedLabels(const LabelingModel& m, const Progress& progress) {
  const int nl = static_cast<int>(m.labels.size());
  std::vector<uint8_t> dominated(nl, 0);
  if (m.base.shell || m.seamCost != SeamCost::Length || nl < 2) return dominated;

  // A dominator holds every face of A, in particular A's rarest face: only
  // the labels holding it need testing. A test first looks up a few more
  // probes, the rarest face of each of kProbes runs of A's (ascending) faces:
  // rare faces lie on A's rim, where the sets of neighbouring directions
  // differ, and runs of face indices spread them over the rim, so that most
  // candidates are rejected in a few binary searches instead of a walk over
  // A. (2,100 caps of a 2,208-face sphere at 2,000 directions: 1.2 s with
  // the rarest face alone.)
  const std::vector<int> count = labelsPerFace(m);
  std::vector<std::array<int, kProbes>> probes(nl);
  tbb::parallel_for(0, nl, [&](int l) {
    std::array<int, kProbes>& p = probes[l];
    p.fill(-1);
    const Label& L = m.labels[l];
    for (int i = 0; i < L.size; ++i) {
      int& best = p[static_cast<int64_t>(i) * kProbes / L.size];
      if (best < 0 || count[L.faces[i]] < count[best]) best = L.faces[i];
    }
    std::swap(p[0], *std::min_element(p.begin(), p.end(), [&](int f, int g) {  // the rarest first
      return g < 0 || (f >= 0 && count[f] < count[g]);
    }));
  });
  auto rarest = [&](int l) { return probes[l][0]; };
  std::vector<uint8_t> isRare(m.numFaces, 0);
  for (int l = 0; l < nl; ++l)
    if (rarest(l) >= 0) isRare[rarest(l)] = 1;

  // CSR of the labels holding each rare face (its size is that face's count).
  std::vector<int64_t> offset(m.numFaces + 1, 0);
  for (int f = 0; f < m.numFaces; ++f) offset[f + 1] = offset[f] + (isRare[f] ? count[f] : 0);
  std::vector<int> holders(offset.back());
  std::vector<std::atomic<int64_t>> fill(m.numFaces);
  for (int f = 0; f < m.numFaces; ++f) fill[f].store(offset[f], std::memory_order_relaxed);
  tbb::parallel_for(0, nl, [&](int l) {
    const Label& L = m.labels[l];
    for (int i = 0; i < L.size; ++i)
      if (isRare[L.faces[i]]) holders[fill[L.faces[i]].fetch_add(1, std::memory_order_relaxed)] = l;
  });

  // The verdict of each label is a plain "exists", so the holders' order
  // (which depends on scheduling) does not matter.
  tbb::parallel_for(0, nl, [&](int a) {
    progress.checkCancel();  // the editor's worker must stop within 100 ms
    const int f = rarest(a);
    if (f < 0) return;  // an empty label is never used anyway
    for (int64_t k = offset[f]; k < offset[f + 1]; ++k) {
      const int b = holders[k];
      if (b == a || m.labels[b].size < m.labels[a].size) continue;
      bool maybe = true;
      for (int p = 1; p < kProbes && maybe && probes[a][p] >= 0; ++p) maybe = holds(m.labels[b], probes[a][p]);
      if (!maybe) continue;
      const Cover c = covers(m.labels[b], m.labels[a]);
      if (c == Cover::kStrict || (c == Cover::kEquivalent && b < a)) {
        dominated[a] = 1;
        return;
      }
    }
  });
  return dominated;
}

}  // namespace parting
