#include "core/gcode.h"

#include "core/errors.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace parting {

namespace {

struct Sample {
  Vec2 p;
  double z;
};

double tipAt(const DropCutter& cutter, const Vec2& p, double floorZ) {
  return std::max(cutter.tipHeight(p.x(), p.y()), floorZ);
}

// Samples a straight move a -> b at `step`, then bisects every interval whose
// midpoint's exact height differs from the straight move by more than tol/4
// (a rise the move would cut into, or a drop it would leave material over),
// down to intervals of step / 256.
std::vector<Sample> sampleMove(const DropCutter& cutter, const Vec2& a, const Vec2& b, const ToolpathOptions& o) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / o.sampleStep)));
  const double minLength = (b - a).norm() / n / 256.0;
  std::vector<Sample> out;
  const auto refine = [&](auto&& self, const Sample& s, const Sample& e, int depth) -> void {
    const Vec2 m = 0.5 * (s.p + e.p);
    const Sample mid{m, tipAt(cutter, m, o.floorZ)};
    const bool off = std::abs(mid.z - 0.5 * (s.z + e.z)) > 0.25 * o.tolerance;
    if (off && depth < 16 && (e.p - s.p).norm() > minLength) {
      self(self, s, mid, depth + 1);
      self(self, mid, e, depth + 1);
    } else {
      out.push_back(e);
    }
  };
  Sample prev{a, tipAt(cutter, a, o.floorZ)};
  out.push_back(prev);
  for (int i = 1; i <= n; ++i) {
    const Vec2 p = a + (b - a) * (static_cast<double>(i) / n);
    const Sample next{p, tipAt(cutter, p, o.floorZ)};
    refine(refine, prev, next, 0);
    prev = next;
  }
  return out;
}

// Drops samples a straight move can replace: from each kept sample, the
// farthest sample such that the move stays within [-tol/4, +tol/2] of every
// skipped one (never noticeably below: that would gouge).
std::vector<Sample> simplify(const std::vector<Sample>& s, double tol) {
  std::vector<Sample> out = {s.front()};
  size_t i = 0;
  while (i + 1 < s.size()) {
    size_t best = i + 1;
    for (size_t j = i + 2; j < s.size() && j < i + 512; ++j) {
      const double len = (s[j].p - s[i].p).norm();
      bool ok = len > 0.0;
      for (size_t k = i + 1; k < j && ok; ++k) {
        const double t = (s[k].p - s[i].p).norm() / len;
        const double dz = s[i].z + t * (s[j].z - s[i].z) - s[k].z;
        ok = dz >= -0.25 * tol && dz <= 0.5 * tol;
      }
      if (!ok) break;
      best = j;
    }
    out.push_back(s[best]);
    i = best;
  }
  return out;
}

// Whether the ball stays within `margin` of the surface along the straight
// move s -> e, by the measure and at the points of `parting check`
// (core/mill_check.cpp: DropCutter::intrusion every radius / 16 along the 3D
// move) and at the midpoints between them. The ends are not looked at.
bool staysClear(const DropCutter& cutter, const Sample& s, const Sample& e, double margin) {
  const Vec3 a(s.p.x(), s.p.y(), s.z), b(e.p.x(), e.p.y(), e.z);
  const double spacing = cutter.radius() * kGougeCheckSpacing;
  const int n = 2 * std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
  for (int k = 1; k < n; ++k)
    if (cutter.intrusion(a + (b - a) * (static_cast<double>(k) / n)) > margin) return false;
  return true;
}

// Gouge-freedom by construction: every move of `s` that the ball would cut
// into the surface along by more than tol/2 (staysClear) is split in two at
// its middle, raised to the exact height there, and the halves are checked
// again -- down to 1/1024 of the sample step, and not where an end itself
// intrudes (a face over the resting ball: splitting cannot help).
std::vector<Sample> clearOfSurface(const DropCutter& cutter, const std::vector<Sample>& s, const ToolpathOptions& o) {
  const double margin = 0.5 * o.tolerance, minLength = o.sampleStep / 1024.0;
  const auto clearEnd = [&](const Sample& q) { return cutter.intrusion(Vec3(q.p.x(), q.p.y(), q.z)) <= margin; };
  std::vector<Sample> out = {s.front()};
  const auto split = [&](auto&& self, const Sample& a, const Sample& b, int depth) -> void {
    if (depth < 24 && (b.p - a.p).norm() > minLength && !staysClear(cutter, a, b, margin)) {
      const Vec2 m = 0.5 * (a.p + b.p);
      const Sample mid{m, tipAt(cutter, m, o.floorZ)};
      if (clearEnd(mid)) {
        self(self, a, mid, depth + 1);
        self(self, mid, b, depth + 1);
        return;
      }
    }
    out.push_back(b);
  };
  for (size_t i = 1; i < s.size(); ++i) split(split, s[i - 1], s[i], 0);
  return out;
}

}  // namespace

std::vector<Vec3> rasterToolpath(const DropCutter& cutter, const ToolpathOptions& o, const Progress& progress) {
  const int lines = std::max(1, static_cast<int>(std::ceil((o.max.y() - o.min.y()) / o.stepover))) + 1;
  // Each raster line and the short connecting move after it, in parallel.
  std::vector<std::vector<Sample>> pieces(2 * lines - 1);
  std::atomic<int> done{0};
  const auto lineY = [&](int l) { return std::min(o.min.y() + l * o.stepover, o.max.y()); };
  const auto lineStart = [&](int l) { return Vec2(l % 2 == 0 ? o.min.x() : o.max.x(), lineY(l)); };
  const auto lineEnd = [&](int l) { return Vec2(l % 2 == 0 ? o.max.x() : o.min.x(), lineY(l)); };
  tbb::parallel_for(0, 2 * lines - 1, [&](int k) {
    progress.checkCancel();
    const int l = k / 2;
    pieces[k] = k % 2 == 0 ? sampleMove(cutter, lineStart(l), lineEnd(l), o)
                           : sampleMove(cutter, lineEnd(l), lineStart(l + 1), o);
    pieces[k] = clearOfSurface(cutter, simplify(pieces[k], o.tolerance), o);
    progress.report("mill: toolpath", double(++done) / (2 * lines - 1));
  });
  std::vector<Vec3> path;
  for (const auto& piece : pieces)
    for (size_t i = path.empty() ? 0 : 1; i < piece.size(); ++i)  // pieces share their end points
      path.emplace_back(piece[i].p.x(), piece[i].p.y(), piece[i].z);
  return path;
}

std::string writeGcode(const std::vector<Vec3>& path, const GcodeHeader& h) {
  std::ostringstream out;
  char buf[160];
  const bool mm = h.units == "mm";
  out << "; " << h.title << "\n";
  out << "; units: " << (mm ? "mm (G21)" : "model units: no G20/G21 is emitted, set the machine to the unit the "
                                           "model is in")
      << "\n";
  std::snprintf(buf, sizeof buf, "; tool: ball end mill, radius %.6f (diameter %.6f); Z is the tool TIP\n",
                h.toolRadius, 2 * h.toolRadius);
  out << buf;
  std::snprintf(buf, sizeof buf, "; finishing raster along X, stepover %.6f, feed %.6g per minute, plunge %.6g\n",
                h.stepover, h.feed, h.plungeFeed);
  out << buf;
  out << "; frame: the part's mill frame (result.json parts[].mill.to_input), Z = fabrication direction\n";
  std::snprintf(buf, sizeof buf, "; stock: X %.6f..%.6f Y %.6f..%.6f Z %.6f..%.6f (Z = 0 is the base plane)\n",
                h.stockMin.x(), h.stockMax.x(), h.stockMin.y(), h.stockMax.y(), h.stockMin.z(), h.stockMax.z());
  out << buf << "; safe Z " << h.safeZ << "\n";
  out << "G90 G17\n" << (mm ? "G21\n" : "");
  if (path.empty()) return out.str() + "M30\n";
  std::snprintf(buf, sizeof buf, "G0 Z%.6f\nG0 X%.6f Y%.6f\n", h.safeZ, path[0].x(), path[0].y());
  out << buf;
  std::snprintf(buf, sizeof buf, "G1 Z%.6f F%.6g\nF%.6g\n", path[0].z(), h.plungeFeed, h.feed);
  out << buf;
  for (size_t i = 1; i < path.size(); ++i) {
    std::snprintf(buf, sizeof buf, "G1 X%.6f Y%.6f Z%.6f\n", path[i].x(), path[i].y(), path[i].z());
    out << buf;
  }
  std::snprintf(buf, sizeof buf, "G0 Z%.6f\nM30\n", h.safeZ);
  out << buf;
  return out.str();
}

std::vector<GcodeMove> parseGcodeMoves(const std::string& text, const std::string& source, const Vec3& start) {
  std::vector<GcodeMove> moves;
  std::istringstream in(text);
  std::string line;
  Vec3 pos = start;
  int mode = 0, lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    const std::string where = "line " + std::to_string(lineNo);
    if (const size_t c = line.find(';'); c != std::string::npos) line.erase(c);
    for (size_t a; (a = line.find('(')) != std::string::npos;) {
      const size_t b = line.find(')', a);
      line.erase(a, b == std::string::npos ? std::string::npos : b - a + 1);
    }
    Vec3 target = pos;
    bool moved = false;
    for (size_t i = 0; i < line.size();) {
      const char letter = static_cast<char>(std::toupper(static_cast<unsigned char>(line[i])));
      if (!std::isalpha(static_cast<unsigned char>(letter))) {
        ++i;
        continue;
      }
      const char* begin = line.c_str() + i + 1;
      char* end = nullptr;
      const double value = std::strtod(begin, &end);
      if (end == begin || !std::isfinite(value)) throw InputError(source, where + ": malformed number after " + letter);
      i = static_cast<size_t>(end - line.c_str());
      if (letter == 'G') {
        const int g = static_cast<int>(std::lround(value));
        if (g == 0 || g == 1) mode = g;
        else if (g == 91 || g == 2 || g == 3) throw InputError(source, where + ": G" + std::to_string(g) + " is not supported");
      } else if (letter == 'X' || letter == 'Y' || letter == 'Z') {
        target[letter - 'X'] = value;
        moved = true;
      }
    }
    if (moved) {
      moves.push_back({pos, target, mode == 0});
      pos = target;
    }
  }
  return moves;
}

}  // namespace parting
