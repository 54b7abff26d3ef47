#include "core/print.h"

#include "core/errors.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>

#include <tbb/parallel_for.h>

namespace parting {

namespace {

constexpr double kPi = 3.14159265358979323846;
// A plate face's normal is within a degree of -d (see printCandidateSets).
const double kCosPlate = std::cos(1.0 * kPi / 180.0);
// Orientation tests of unit normals against cos(alpha_hang) tolerate round-off.
constexpr double kCosSlack = 1e-9;
// Share of the longest side faces may lie above the plate and still rest on it.
constexpr double kDefaultBaseTolerance = 0.002;

uint64_t hashFaces(const std::vector<int>& faces) {
  uint64_t h = 1469598103934665603ull;
  for (const int f : faces) h = (h ^ static_cast<uint32_t>(f)) * 1099511628211ull;
  return h;
}

// Drops empty sets and sets with the same faces as an earlier one.
void dropDuplicateSets(std::vector<CandidateSet>& sets) {
  std::vector<uint64_t> hash(sets.size());
  for (size_t i = 0; i < sets.size(); ++i) hash[i] = hashFaces(sets[i].faces);
  std::vector<size_t> order(sets.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return hash[a] != hash[b] ? hash[a] < hash[b] : a < b; });
  std::vector<char> keep(sets.size(), 1);
  for (size_t i = 0; i < order.size(); ++i) {
    const size_t a = order[i];
    if (sets[a].faces.empty()) keep[a] = 0;
    for (size_t j = i + 1; keep[a] && j < order.size() && hash[order[j]] == hash[a]; ++j)
      if (keep[order[j]] && sets[order[j]].faces == sets[a].faces) keep[order[j]] = 0;
  }
  size_t n = 0;
  for (size_t i = 0; i < sets.size(); ++i)
    if (keep[i] && n++ != i) sets[n - 1] = std::move(sets[i]);  // never self-move: it may empty the set
  sets.resize(n);
}

}  // namespace


int mergeSmallParts(const TriMesh& mesh, const MeshTopology& topology, const std::vector<double>& areas,
                    std::vector<Part>& parts, std::vector<int>& facePart) {
  const int count = static_cast<int>(parts.size());
  double total = 0.0;
  for (const double a : areas) total += a;
  std::vector<double> partArea(count, 0.0);
  std::vector<int> partFaces(count, 0);
  for (size_t f = 0; f < facePart.size(); ++f) partArea[facePart[f]] += areas[f], ++partFaces[facePart[f]];
  std::vector<int> owner(count);  // union-find style: the part each part went into
  std::iota(owner.begin(), owner.end(), 0);
  const auto find = [&](int p) {
    while (owner[p] != p) p = owner[p] = owner[owner[p]];
    return p;
  };
  std::vector<std::vector<int>> members(count);
  for (size_t f = 0; f < facePart.size(); ++f) members[facePart[f]].push_back(static_cast<int>(f));
  int merged = 0;
  std::vector<double> shared(count, 0.0);
  for (bool again = true; again;) {
    again = false;
    int smallest = -1;
    for (int p = 0; p < count; ++p)
      if (find(p) == p && partFaces[p] > 0 &&
          (partFaces[p] < kMinPrintPartFaces || partArea[p] < kMinPrintPartShare * total) &&
          (smallest < 0 || partArea[p] < partArea[smallest]))
        smallest = p;
    if (smallest < 0) break;
    std::fill(shared.begin(), shared.end(), 0.0);
    for (const int f : members[smallest])
      for (const int e : topology.faceEdges[f]) {
        const int g = topology.otherFace(e, f);
        if (g < 0 || find(facePart[g]) == smallest) continue;
        const auto& ev = topology.edgeVertices[e];
        shared[find(facePart[g])] += (mesh.V[ev[0]] - mesh.V[ev[1]]).norm();
      }
    const int into = static_cast<int>(std::max_element(shared.begin(), shared.end()) - shared.begin());
    if (!(shared[into] > 0.0)) {  // no neighbour (a component of its own): it stays, look no further at it
      partFaces[smallest] = -partFaces[smallest];
      again = true;
      continue;
    }
    owner[smallest] = into;
    for (const int f : members[smallest]) facePart[f] = into;
    members[into].insert(members[into].end(), members[smallest].begin(), members[smallest].end());
    members[smallest].clear();
    partArea[into] += partArea[smallest];
    partFaces[into] += partFaces[smallest];
    ++merged;
    again = true;
  }
  if (merged == 0) return 0;
  // Survivors by decreasing face count (ties: smallest face first), renumbered.
  std::vector<int> survivors;
  for (int p = 0; p < count; ++p)
    if (!members[p].empty()) {
      std::sort(members[p].begin(), members[p].end());
      survivors.push_back(p);
    }
  std::sort(survivors.begin(), survivors.end(), [&](int a, int b) {
    return members[a].size() != members[b].size() ? members[a].size() > members[b].size()
                                                  : members[a].front() < members[b].front();
  });
  std::vector<Part> out;
  std::vector<int> newId(count, -1);
  for (const int p : survivors) {
    newId[p] = static_cast<int>(out.size());
    out.push_back({parts[p].label, parts[p].direction, members[p]});
  }
  for (int& p : facePart) p = newId[p];
  parts = std::move(out);
  return merged;
}

void validatePrintOptions(const PrintOptions& o) {
  if (!(std::isfinite(o.overhangAngle) && o.overhangAngle >= 0.0 && o.overhangAngle < 90.0))
    throw InputError("invalid parameter: --overhang-angle must be in [0, 90) degrees from vertical");
  if (o.baseTolerance && !(std::isfinite(*o.baseTolerance) && *o.baseTolerance >= 0.0))
    throw InputError("invalid parameter: --base-tolerance must be a non-negative length");
}

std::vector<Vec3> standingDirections(const std::vector<Vec3>& normals, const std::vector<double>& areas,
                                     double minShare, int maxCount) {
  // Normals rounded to a grid of 1/64 per component (under a degree) group
  // the faces of one plane; sorting the keys keeps this O(F log F).
  constexpr double kCells = 64.0;
  struct Entry {
    std::array<int, 3> key;
    int face;
  };
  std::vector<Entry> entries;
  entries.reserve(normals.size());
  double total = 0.0;
  for (size_t f = 0; f < normals.size(); ++f) {
    total += areas[f];
    if (!(areas[f] > 0.0)) continue;
    const Vec3 q = normals[f] * kCells;
    entries.push_back({{int(std::lround(q.x())), int(std::lround(q.y())), int(std::lround(q.z()))}, int(f)});
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.key < b.key; });
  std::vector<std::pair<double, Vec3>> regions;  // area, area-weighted normal
  for (size_t i = 0; i < entries.size();) {
    size_t j = i;
    double area = 0.0;
    Vec3 n = Vec3::Zero();
    for (; j < entries.size() && entries[j].key == entries[i].key; ++j) {
      area += areas[entries[j].face];
      n += areas[entries[j].face] * normals[entries[j].face];
    }
    if (area >= minShare * total && n.norm() > 0.0) regions.emplace_back(area, n.normalized());
    i = j;
  }
  std::sort(regions.begin(), regions.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Vec3> out;
  for (size_t i = 0; i < regions.size() && static_cast<int>(out.size()) < maxCount; ++i) out.push_back(-regions[i].second);
  return out;
}

double PrintSettings::cosLimit() const { return std::cos(overhangAngle * kPi / 180.0); }

PrintSettings resolvePrintOptions(const PrintOptions& o, double longestSide) {
  PrintSettings s;
  s.overhangAngle = o.overhangAngle;
  s.baseTolerance = o.baseTolerance ? *o.baseTolerance : kDefaultBaseTolerance * longestSide;
  return s;
}

std::vector<CandidateSet> printCandidateSets(const TriMesh& mesh, const std::vector<Vec3>& normals,
                                             const std::vector<double>& areas, const std::vector<Vec3>& directions,
                                             double overhangAngle, double plateTolerance, const Progress& progress) {
  const double cosLimit = std::cos(overhangAngle * kPi / 180.0);
  std::vector<CandidateSet> sets(directions.size());
  std::atomic<int> done{0};
  std::atomic<bool> cancelled{false};
  tbb::parallel_for(size_t(0), directions.size(), [&](size_t l) {
    if (cancelled || progress.cancelled()) {
      cancelled = true;
      return;
    }
    CandidateSet& s = sets[l];
    const Vec3 d = directions[l].normalized();
    s.direction = d;
    double lowest = std::numeric_limits<double>::infinity();
    for (const Vec3& p : mesh.V) lowest = std::min(lowest, d.dot(p));
    for (int f = 0; f < mesh.numFaces(); ++f) {
      const double c = d.dot(normals[f]);
      bool allowed = c >= -cosLimit - kCosSlack;  // Eq. 17
      if (!allowed && c <= -kCosPlate) {
        const Face& t = mesh.F[f];
        allowed = std::max({d.dot(mesh.V[t[0]]), d.dot(mesh.V[t[1]]), d.dot(mesh.V[t[2]])}) <= lowest + plateTolerance;
      }
      if (!allowed) continue;
      s.faces.push_back(f);
      s.area += areas[f];
    }
    s.flags.assign(s.faces.size(), 0);  // (C2) does not apply: no flipped or occluded faces, no Eq. 7 hard terms
    progress.report("print sets", double(++done) / directions.size());
  });
  if (cancelled) throw Cancelled();
  dropDuplicateSets(sets);
  return sets;
}

SupportReport printSupport(const TriMesh& solid, const Vec3& upIn, const PrintSettings& settings,
                           std::vector<uint8_t>* faceNeedsSupport) {
  SupportReport r;
  if (faceNeedsSupport) faceNeedsSupport->assign(solid.F.size(), 0);
  if (solid.V.empty() || !(upIn.norm() > 0.0)) return r;
  const Vec3 up = upIn.normalized();
  std::vector<double> h(solid.V.size());
  double lowest = std::numeric_limits<double>::infinity();
  for (size_t v = 0; v < h.size(); ++v) lowest = std::min(lowest, h[v] = up.dot(solid.V[v]));
  const double plate = lowest + settings.baseTolerance, cosLimit = settings.cosLimit();
  std::vector<char> hasLowerOrEqual(h.size(), 0);
  for (size_t f = 0; f < solid.F.size(); ++f) {
    const Face& t = solid.F[f];
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (h[b] <= h[a]) hasLowerOrEqual[a] = 1;
      if (h[a] <= h[b]) hasLowerOrEqual[b] = 1;
    }
    const Vec3 n = (solid.V[t[1]] - solid.V[t[0]]).cross(solid.V[t[2]] - solid.V[t[0]]);
    const double area = 0.5 * n.norm();
    if (!(area > 0.0)) continue;
    if (std::max({h[t[0]], h[t[1]], h[t[2]]}) <= plate) {
      r.baseArea += area;
    } else if (up.dot(n) < (-cosLimit - kCosSlack) * n.norm()) {  // Eq. 17 violated above the plate
      r.supportArea += area;
      ++r.supportFaces;
      if (faceNeedsSupport) (*faceNeedsSupport)[f] = 1;
    }
  }
  for (size_t v = 0; v < h.size(); ++v) r.islands += !hasLowerOrEqual[v] && h[v] > plate;
  return r;
}

}  // namespace parting
