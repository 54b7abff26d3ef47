#include "core/mrf_io.h"

#include "core/errors.h"
#include "core/label_dominance.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <sstream>
#include <string_view>

namespace parting {

namespace {

constexpr int kBlockSize = 256;  // faces per block: ~1.5k blocks at 400k faces

void checkLabelSet(const LabelingModel::Label& L, int numFaces, size_t flagCount, int l) {
  if (flagCount != static_cast<size_t>(L.size))
    throw InputError("candidate set " + std::to_string(l) + ": " + std::to_string(flagCount) + " flags for " +
                     std::to_string(L.size) + " faces");
  for (int i = 0; i < L.size; ++i)
    if (L.faces[i] < 0 || L.faces[i] >= numFaces || (i > 0 && L.faces[i] <= L.faces[i - 1]))
      throw InputError("candidate set " + std::to_string(l) + ": face entry " + std::to_string(i) +
                       " is out of range or not ascending");
}

void buildAdjacency(LabelingModel& m) {
  m.adjOffset.assign(m.numFaces + 1, 0);
  m.totalLength = 0.0;
  for (const SeamEdge& e : m.edges) {
    if (e.f < 0 || e.g < 0 || e.f >= m.numFaces || e.g >= m.numFaces || e.f == e.g || !(e.length >= 0.0))
      throw InputError("edge between faces " + std::to_string(e.f) + " and " + std::to_string(e.g) + " is invalid");
    ++m.adjOffset[e.f + 1];
    ++m.adjOffset[e.g + 1];
    m.totalLength += e.length;
  }
  for (int f = 0; f < m.numFaces; ++f) m.adjOffset[f + 1] += m.adjOffset[f];
  m.adjEdge.resize(m.adjOffset.back());
  m.adjFace.resize(m.adjOffset.back());
  m.adjLength.resize(m.adjOffset.back());
  std::vector<int> fill(m.adjOffset.begin(), m.adjOffset.end() - 1);
  for (int e = 0; e < static_cast<int>(m.edges.size()); ++e) {
    const SeamEdge& edge = m.edges[e];
    for (const auto& [from, to] : {std::pair(edge.f, edge.g), std::pair(edge.g, edge.f)}) {
      const int k = fill[from]++;
      m.adjEdge[k] = e;
      m.adjFace[k] = to;
      m.adjLength[k] = edge.length;
    }
  }
}

/// Blocks grown breadth-first to kBlockSize faces: compact patches whatever the
/// face order of the file, so that a label's blocks approximate its region.
void buildFaceBlocks(LabelingModel& m) {
  m.faceBlock.assign(m.numFaces, -1);
  std::vector<int> queue;
  queue.reserve(kBlockSize);
  m.numBlocks = 0;
  for (int seed = 0; seed < m.numFaces; ++seed) {
    if (m.faceBlock[seed] >= 0) continue;
    queue.assign(1, seed);
    m.faceBlock[seed] = m.numBlocks;
    for (size_t head = 0; head < queue.size() && queue.size() < kBlockSize; ++head) {
      const int f = queue[head];
      for (int k = m.adjOffset[f]; k < m.adjOffset[f + 1] && queue.size() < kBlockSize; ++k) {
        const SeamEdge& e = m.edges[m.adjEdge[k]];
        const int g = e.f == f ? e.g : e.f;
        if (m.faceBlock[g] < 0) {
          m.faceBlock[g] = m.numBlocks;
          queue.push_back(g);
        }
      }
    }
    ++m.numBlocks;
  }
  m.blockWords = (m.numBlocks + 63) / 64;
}

void buildLabelBlocks(LabelingModel& m) {
  const int nl = static_cast<int>(m.labels.size());
  m.labelBlockBits.assign(static_cast<size_t>(nl) * m.blockWords, 0);
  std::vector<int> counts(nl, 0);
  tbb::parallel_for(0, nl, [&](int l) {
    uint64_t* bits = &m.labelBlockBits[static_cast<size_t>(l) * m.blockWords];
    const LabelingModel::Label& L = m.labels[l];
    for (int i = 0; i < L.size; ++i) {
      const int b = m.faceBlock[L.faces[i]];
      bits[b >> 6] |= uint64_t(1) << (b & 63);
    }
    for (int w = 0; w < m.blockWords; ++w) counts[l] += __builtin_popcountll(bits[w]);
  });
  m.labelBlockOffset.assign(nl + 1, 0);
  for (int l = 0; l < nl; ++l) m.labelBlockOffset[l + 1] = m.labelBlockOffset[l] + counts[l];
  m.labelBlocks.resize(m.labelBlockOffset.back());
  tbb::parallel_for(0, nl, [&](int l) {
    const uint64_t* bits = &m.labelBlockBits[static_cast<size_t>(l) * m.blockWords];
    int out = m.labelBlockOffset[l];
    for (int w = 0; w < m.blockWords; ++w)
      for (uint64_t word = bits[w]; word; word &= word - 1) m.labelBlocks[out++] = w * 64 + __builtin_ctzll(word);
  });
}

void finishModel(LabelingModel& m, bool withBlocks, const Progress& progress = {}) {
  buildAdjacency(m);
  m.totalWeight = 0.0;
  m.maxLabelSize = 0;
  for (const LabelingModel::Label& L : m.labels) {
    if (!(L.weight >= 0.0) || !std::isfinite(L.weight)) throw InputError("label weight must be finite and >= 0");
    m.totalWeight += L.weight;
    m.maxLabelSize = std::max(m.maxLabelSize, L.size);
  }
  if (withBlocks) {
    buildFaceBlocks(m);
    buildLabelBlocks(m);
    m.dominated = dominatedLabels(m, progress);
  }
}

}  // namespace

std::shared_ptr<LabelingModel> LabelingModel::fromSegmentation(const SegmentationProblem& p, bool withBlocks,
                                                                const Progress& progress) {
  if (!p.mesh || !p.topology || !p.sets) throw InputError("segmentation problem without mesh, topology or sets");
  auto m = std::make_shared<LabelingModel>();
  m->base = p;
  m->seamCost = p.seamCost;
  m->numFaces = p.mesh->numFaces();
  if (static_cast<int>(p.topology->faceNeighbors.size()) != m->numFaces)
    throw InputError("topology does not match the mesh (" + std::to_string(p.topology->faceNeighbors.size()) +
                     " faces vs " + std::to_string(m->numFaces) + ")");
  const std::vector<CandidateSet>& sets = *p.sets;
  m->labels.resize(sets.size());
  for (size_t l = 0; l < sets.size(); ++l)
    m->labels[l] = {sets[l].direction, 1.0, sets[l].faces.data(), sets[l].flags.data(),
                    static_cast<int>(sets[l].faces.size())};
  std::vector<std::exception_ptr> errors(sets.size());
  tbb::parallel_for(size_t(0), sets.size(), [&](size_t l) {
    try {
      checkLabelSet(m->labels[l], m->numFaces, sets[l].flags.size(), static_cast<int>(l));
    } catch (...) {
      errors[l] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : errors)  // the first bad set, whatever the scheduling
    if (e) std::rethrow_exception(e);
  m->edges = seamEdges(*p.mesh, *p.topology);
  m->boundary.assign(m->numFaces, 0);
  for (int f = 0; f < m->numFaces; ++f)
    for (int g : p.topology->faceNeighbors[f])
      if (g < 0) m->boundary[f] = 1;
  finishModel(*m, withBlocks, progress);
  return m;
}

std::shared_ptr<LabelingModel> LabelingModel::fromMrf(const MrfProblem& p, bool withBlocks, const Progress& progress) {
  auto m = std::make_shared<LabelingModel>();
  m->base.lambda = p.lambda;
  m->base.shell = p.shell;
  m->numFaces = p.numFaces;
  if (!p.weights.empty() && p.weights.size() != p.labels.size())
    throw InputError("MRF problem: " + std::to_string(p.weights.size()) + " weights for " +
                     std::to_string(p.labels.size()) + " labels");
  m->labels.resize(p.labels.size());
  for (size_t l = 0; l < p.labels.size(); ++l) {
    const CandidateSet& s = p.labels[l];
    m->labels[l] = {s.direction, p.weights.empty() ? 1.0 : p.weights[l], s.faces.data(), s.flags.data(),
                    static_cast<int>(s.faces.size())};
    checkLabelSet(m->labels[l], m->numFaces, s.flags.size(), static_cast<int>(l));
  }
  m->edges = p.edges;
  m->boundary.assign(m->numFaces, 0);  // the file's allowed labels already obey the boundary rule
  finishModel(*m, withBlocks, progress);
  return m;
}

std::vector<uint8_t> LabelingModel::faceMasks(const UserConstraints& c) const {
  const auto check = [&](const std::vector<uint8_t>& v, const char* what) {
    if (!v.empty() && static_cast<int>(v.size()) != numFaces)
      throw InputError(std::string("constraints: ") + what + " mask has " + std::to_string(v.size()) +
                       " entries for " + std::to_string(numFaces) + " faces");
  };
  check(c.noDeform, "no-deform");
  check(c.noSeam, "no-seam");
  std::vector<uint8_t> mask(numFaces, 0);
  for (int f = 0; f < numFaces; ++f) {
    if (!c.noDeform.empty() && c.noDeform[f]) mask[f] |= kMaskNoDeform;
    if (!c.noSeam.empty() && c.noSeam[f]) mask[f] |= kMaskUserNoSeam;
    if (boundary[f]) mask[f] |= kMaskBoundary;
  }
  return mask;
}

Energy LabelingModel::evaluate(const std::vector<uint8_t>& masks, double lambda, bool shell,
                               const std::vector<int>& labeling) const {
  const int nl = static_cast<int>(labels.size());
  if (static_cast<int>(labeling.size()) != numFaces)
    throw InputError("labeling has " + std::to_string(labeling.size()) + " entries for " + std::to_string(numFaces) +
                     " faces");
  for (int f = 0; f < numFaces; ++f)
    if (labeling[f] < 0 || labeling[f] >= nl)
      throw InputError("labeling: face " + std::to_string(f) + " has label " + std::to_string(labeling[f]) +
                       ", outside the " + std::to_string(nl) + " labels");
  std::vector<uint8_t> state(numFaces, 0);  // bit 0: labelled by an allowed entry, bit 1: no-seam
  tbb::parallel_for(0, nl, [&](int l) {     // a face is written only by its own label: no race
    const Label& L = labels[l];
    for (int i = 0; i < L.size; ++i) {
      const int f = L.faces[i];
      if (labeling[f] == l && entryAllowed(L.flags[i], masks[f]))
        state[f] = 1 | (entryNoSeam(L.flags[i], masks[f]) ? 2 : 0);
    }
  });
  Energy energy;
  std::vector<char> used(nl, 0);
  for (int f = 0; f < numFaces; ++f) {
    used[labeling[f]] = 1;
    if (!(state[f] & 1)) {
      ++energy.hard;  // Eq. 6
      state[f] = 2;
    }
  }
  for (const SeamEdge& e : edges) {
    const PairCost c = pairCost(e, labeling[e.f], state[e.f] & 2, labeling[e.g], state[e.g] & 2, shell);
    if (c == kHard) ++energy.hard;
    if (c == kSeam) energy.seam += seamValue(e, labeling[e.f], labeling[e.g]);
  }
  for (int l = 0; l < nl; ++l)
    if (used[l]) energy.labelCost += lambda * labels[l].weight;
  return energy;
}

Energy evaluateEnergy(const MrfProblem& problem, const std::vector<int>& labels) {
  const auto model = LabelingModel::fromMrf(problem, false);
  return model->evaluate(model->faceMasks({}), problem.lambda, problem.shell, labels);
}

SegmentResult segmentMrf(const MrfProblem& problem, const SegmentOptions& options, const Progress& progress) {
  return segment(AlphaExpansionSolver::prepare(problem, progress), options, progress);
}

// ---------------------------------------------------------------------------
// Writing

namespace {

/// Buffered writer to `path.tmp`, renamed to `path` by finish().
class MrfWriter {
 public:
  explicit MrfWriter(const std::string& path) : path_(path), tmp_(path + ".tmp") {
    file_ = std::fopen(tmp_.c_str(), "wb");
    if (!file_) throw InputError(path, "cannot open for writing");
    buffer_.reserve(kFlush + 256);
  }
  ~MrfWriter() {
    if (file_) {
      std::fclose(file_);
      std::remove(tmp_.c_str());
    }
  }
  void text(std::string_view s) { buffer_.append(s); }
  void integer(long long v) {
    char b[24];
    buffer_.append(b, std::to_chars(b, b + sizeof b, v).ptr);
  }
  void real(double v) {  // exactly "%.17g"
    char b[40];
    buffer_.append(b, std::snprintf(b, sizeof b, "%.17g", v));
  }
  void space() { buffer_.push_back(' '); }
  void endLine() {
    buffer_.push_back('\n');
    if (buffer_.size() >= kFlush) flush();
  }
  void finish() {
    flush();
    const bool ok = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok || std::rename(tmp_.c_str(), path_.c_str()) != 0) {
      std::remove(tmp_.c_str());
      throw InputError(path_, "cannot write");
    }
  }

 private:
  static constexpr size_t kFlush = size_t(1) << 20;
  void flush() {
    if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
      throw InputError(path_, "write failed");
    buffer_.clear();
  }
  std::string path_, tmp_, buffer_;
  std::FILE* file_ = nullptr;
};

/// The face lines need label lists per face, the sets hold face lists per
/// label. Transposing in chunks of faces keeps the extra memory at one chunk
/// instead of a second copy of all ~1e8 entries.
void writeFaceLines(MrfWriter& out, const LabelingModel& m, const std::vector<uint8_t>& masks) {
  constexpr int kChunk = 8192;
  const int nl = static_cast<int>(m.labels.size());
  std::vector<int> cursor(nl, 0), offset(kChunk + 1), fill(kChunk);
  std::vector<std::pair<int, uint8_t>> entries;  // (label, no-seam) of the chunk's faces, grouped by face
  for (int f0 = 0; f0 < m.numFaces; f0 += kChunk) {
    const int f1 = std::min(m.numFaces, f0 + kChunk);
    std::fill(offset.begin(), offset.end(), 0);
    for (int pass = 0; pass < 2; ++pass) {
      for (int l = 0; l < nl; ++l) {
        const LabelingModel::Label& L = m.labels[l];
        int i = cursor[l];
        for (; i < L.size && L.faces[i] < f1; ++i) {
          const int f = L.faces[i];
          if (!LabelingModel::entryAllowed(L.flags[i], masks[f])) continue;
          if (pass == 0)
            ++offset[f - f0 + 1];
          else
            entries[fill[f - f0]++] = {l, LabelingModel::entryNoSeam(L.flags[i], masks[f]) ? 1 : 0};
        }
        if (pass == 1) cursor[l] = i;
      }
      if (pass == 0) {
        for (int k = 0; k < kChunk; ++k) offset[k + 1] += offset[k];
        entries.resize(offset[kChunk]);
        std::copy(offset.begin(), offset.end() - 1, fill.begin());
      }
    }
    for (int f = f0; f < f1; ++f) {
      const int k = f - f0;
      out.integer(offset[k + 1] - offset[k]);
      for (int j = offset[k]; j < offset[k + 1]; ++j) {
        out.space();
        out.integer(entries[j].first);
        out.text(entries[j].second ? " 1" : " 0");
      }
      out.endLine();
    }
  }
}

void writeModel(const std::string& path, const LabelingModel& m, const std::vector<uint8_t>& masks, double lambda,
                bool shell) {
  MrfWriter out(path);
  out.text("parting-mrf 1\nlambda ");
  out.real(lambda);
  out.text("\nlabels ");
  out.integer(static_cast<long long>(m.labels.size()));
  out.endLine();
  for (const LabelingModel::Label& L : m.labels) {
    for (int i = 0; i < 3; ++i) {
      out.real(L.direction[i]);
      out.space();
    }
    out.real(L.weight);
    out.endLine();
  }
  out.text("faces ");
  out.integer(m.numFaces);
  out.endLine();
  writeFaceLines(out, m, masks);
  out.text("edges ");
  out.integer(static_cast<long long>(m.edges.size()));
  out.endLine();
  for (const SeamEdge& e : m.edges) {
    out.integer(e.f);
    out.space();
    out.integer(e.g);
    for (const double v : {e.length, e.tf.x(), e.tf.y(), e.tf.z(), e.tg.x(), e.tg.y(), e.tg.z()}) {
      out.space();
      out.real(v);
    }
    out.endLine();
  }
  out.text(shell ? "shell 1\n" : "shell 0\n");
  out.finish();
}

}  // namespace

void writeMrf(const std::string& path, const SegmentationProblem& problem) {
  if (problem.seamCost != SeamCost::Length)
    throw InputError(path + ": the MRF format holds Eq. 7 seam lengths only, not the print process's Eq. 18 costs");
  const auto model = LabelingModel::fromSegmentation(problem, false);
  writeModel(path, *model, model->faceMasks(problem.constraints), problem.lambda, problem.shell);
}

void writeMrf(const std::string& path, const MrfProblem& problem) {
  const auto model = LabelingModel::fromMrf(problem, false);
  writeModel(path, *model, model->faceMasks({}), problem.lambda, problem.shell);
}

// ---------------------------------------------------------------------------
// Reading

namespace {

/// Line-oriented tokenizer over the whole file, with "path: line N: ..." errors.
class MrfReader {
 public:
  MrfReader(const std::string& path, std::string text) : path_(path), text_(std::move(text)) {}

  /// Moves to the next line; throws at the end of the file.
  void nextLine(const char* expected) {
    if (pos_ >= text_.size()) fail(std::string("unexpected end of file, expected ") + expected);
    const size_t end = std::min(text_.find('\n', pos_), text_.size());
    line_ = std::string_view(text_).substr(pos_, end - pos_);
    if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
    pos_ = end + 1;
    ++lineNo_;
  }
  std::string_view token(const char* what) {
    size_t i = 0;
    while (i < line_.size() && line_[i] == ' ') ++i;
    size_t j = i;
    while (j < line_.size() && line_[j] != ' ') ++j;
    if (i == j) fail(std::string("missing ") + what);
    const std::string_view t = line_.substr(i, j - i);
    line_.remove_prefix(j);
    return t;
  }
  long long integer(const char* what, long long lo, long long hi) {
    const std::string_view t = token(what);
    long long v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size() || v < lo || v > hi)
      fail(std::string("bad ") + what + " '" + std::string(t) + "'");
    return v;
  }
  double real(const char* what) {
    const std::string_view t = token(what);
    double v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(v))
      fail(std::string("bad ") + what + " '" + std::string(t) + "'");
    return v;
  }
  void keyword(const char* word) {
    if (token(word) != word) fail(std::string("expected '") + word + "'");
  }
  void endOfLine() {
    if (line_.find_first_not_of(' ') != std::string_view::npos) fail("unexpected trailing text");
  }
  bool atEnd() const { return text_.find_first_not_of(" \r\n", pos_) == std::string::npos; }
  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(path_, "line " + std::to_string(lineNo_) + ": " + problem);
  }

 private:
  std::string path_, text_;
  size_t pos_ = 0;
  int64_t lineNo_ = 0;
  std::string_view line_;
};

std::string readWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void readFaceLine(MrfReader& in, MrfProblem& p, int f) {
  const int nl = static_cast<int>(p.labels.size());
  in.nextLine("a face line");
  const int k = static_cast<int>(in.integer("label count", 0, nl));
  int previous = -1;
  for (int j = 0; j < k; ++j) {
    const int l = static_cast<int>(in.integer("label", 0, nl - 1));
    if (l <= previous) in.fail("labels of face " + std::to_string(f) + " are not ascending");
    previous = l;
    const bool noSeam = in.integer("no-seam flag", 0, 1) != 0;
    p.labels[l].faces.push_back(f);
    p.labels[l].flags.push_back(noSeam ? kOccluded : 0);
  }
  in.endOfLine();
}

void readEdgeLine(MrfReader& in, MrfProblem& p) {
  in.nextLine("an edge line");
  SeamEdge e;
  e.f = static_cast<int>(in.integer("face", 0, p.numFaces - 1));
  e.g = static_cast<int>(in.integer("face", 0, p.numFaces - 1));
  if (e.f == e.g) in.fail("edge joins face " + std::to_string(e.f) + " to itself");
  e.length = in.real("length");
  if (e.length < 0.0) in.fail("negative edge length");
  for (int i = 0; i < 3; ++i) e.tf[i] = in.real("tangent");
  for (int i = 0; i < 3; ++i) e.tg[i] = in.real("tangent");
  in.endOfLine();
  p.edges.push_back(e);
}

}  // namespace

MrfProblem readMrf(const std::string& path) {
  MrfReader in(path, readWholeFile(path));
  MrfProblem p;
  in.nextLine("the header");
  in.keyword("parting-mrf");
  if (in.integer("version", 0, 1 << 30) != 1) in.fail("unsupported version");
  in.endOfLine();
  in.nextLine("lambda");
  in.keyword("lambda");
  p.lambda = in.real("lambda");
  if (p.lambda < 0.0) in.fail("negative lambda");
  in.endOfLine();
  in.nextLine("labels");
  in.keyword("labels");
  const int nl = static_cast<int>(in.integer("label count", 0, 1 << 30));
  in.endOfLine();
  p.labels.resize(nl);
  p.weights.resize(nl);
  for (int l = 0; l < nl; ++l) {
    in.nextLine("a label line");
    for (int i = 0; i < 3; ++i) p.labels[l].direction[i] = in.real("direction");
    p.weights[l] = in.real("weight");
    if (p.weights[l] < 0.0) in.fail("negative label weight");
    in.endOfLine();
  }
  in.nextLine("faces");
  in.keyword("faces");
  p.numFaces = static_cast<int>(in.integer("face count", 0, (1ll << 31) - 1));
  in.endOfLine();
  for (int f = 0; f < p.numFaces; ++f) readFaceLine(in, p, f);
  in.nextLine("edges");
  in.keyword("edges");
  const int64_t ne = in.integer("edge count", 0, (1ll << 31) - 1);
  in.endOfLine();
  p.edges.reserve(ne);
  for (int64_t e = 0; e < ne; ++e) readEdgeLine(in, p);
  in.nextLine("shell");
  in.keyword("shell");
  p.shell = in.integer("shell flag", 0, 1) != 0;
  in.endOfLine();
  if (!in.atEnd()) in.fail("unexpected content after 'shell'");
  for (CandidateSet& s : p.labels) s.area = 0.0;
  return p;
}

}  // namespace parting
