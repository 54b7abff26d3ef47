#include "core/directions.h"

#include "core/errors.h"
#include "core/projection.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace parting {

std::vector<Vec3> sampleDirections(int count) {
  std::vector<Vec3> dirs;
  if (count <= 0) return dirs;
  dirs.reserve(count);
  // Spherical Fibonacci lattice: equal-area bands in z (Archimedes), longitudes
  // advancing by the golden angle, so no two samples line up.
  const double goldenAngle = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = goldenAngle * i;
    dirs.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    dirs.back().normalize();
  }
  return dirs;
}

namespace {

// Indices of the k directions nearest to dirs[i] (largest dot product), i excluded.
// Brute force: the direction count is in the hundreds, not the face count.
std::vector<int> nearestDirections(const std::vector<Vec3>& dirs, int i, int k, std::vector<int>& order) {
  order.resize(dirs.size());
  std::iota(order.begin(), order.end(), 0);
  order.erase(order.begin() + i);
  k = std::min<int>(k, static_cast<int>(order.size()));
  auto closer = [&](int a, int b) {
    const double da = dirs[i].dot(dirs[a]), db = dirs[i].dot(dirs[b]);
    return da != db ? da > db : a < b;
  };
  std::partial_sort(order.begin(), order.begin() + k, order.end(), closer);
  return std::vector<int>(order.begin(), order.begin() + k);
}

// A local maximum beats every neighbour; an equal score counts as a win only
// against a higher index, so a plateau has exactly one maximum.
bool isLocalMaximum(const std::vector<double>& score, int i, const std::vector<int>& neighbors) {
  for (int j : neighbors)
    if (score[j] > score[i] || (score[j] == score[i] && j < i)) return false;
  return true;
}

}  // namespace

std::vector<Vec3> refineDirections(const std::vector<Vec3>& dirs, const std::vector<double>& score,
                                   const DirectionOptions& options) {
  if (score.size() != dirs.size())
    throw InputError("refineDirections: " + std::to_string(score.size()) + " scores for " +
                     std::to_string(dirs.size()) + " directions");
  std::vector<Vec3> out = dirs;
  const int n = static_cast<int>(dirs.size());
  if (n < 2 || options.refineMaxima <= 0 || options.refineSamples <= 0) return out;

  std::vector<int> maxima, scratch;
  for (int i = 0; i < n; ++i)
    if (isLocalMaximum(score, i, nearestDirections(dirs, i, options.neighbors, scratch))) maxima.push_back(i);
  std::sort(maxima.begin(), maxima.end(), [&](int a, int b) { return score[a] != score[b] ? score[a] > score[b] : a < b; });
  if (static_cast<int>(maxima.size()) > options.refineMaxima) maxima.resize(options.refineMaxima);

  // Sec 4.3: sample a small cap around each maximum. The ring radius is tied to
  // the mean spacing of the current samples so new directions fall between them.
  const double spacing = std::sqrt(4.0 * M_PI / n);
  const double rho = options.refineRadius * spacing;
  for (int m : maxima) {
    const ProjectionFrame frame = makeFrame(dirs[m]);
    for (int s = 0; s < options.refineSamples; ++s) {
      const double t = 2.0 * M_PI * s / options.refineSamples;
      const Vec3 p = std::cos(rho) * frame.d + std::sin(rho) * (std::cos(t) * frame.u + std::sin(t) * frame.v);
      out.push_back(p.normalized());
    }
  }
  return out;
}

namespace {

// Per-thread buffers for one direction's component search, reused across directions.
struct ComponentScratch {
  std::vector<char> front;
  std::vector<int> parent;   // union-find over faces
  std::vector<double> area;  // component area, at each root
};

int findRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];  // path halving
  return x;
}

// Union-find in face order rather than a BFS: sequential memory access, which
// is what makes 600 directions x 400k faces cheap. Returns the largest front
// component's area for d and, in *opposite, the largest back component's,
// which is -d's score unless a face has d.n = 0 exactly (it faces both):
// then *opposite is NaN.
double largestComponentArea(const MeshTopology& topo, const std::vector<double>& areas,
                            const std::vector<Vec3>& normals, const Vec3& d, ComponentScratch& s,
                            double* opposite) {
  const int nf = static_cast<int>(areas.size());
  // A score, not a constraint: the plain sign of d.n is accurate enough here
  // (buildCandidateSets decides (C1) exactly). (-d).n is exactly -(d.n).
  bool tangent = false;
  for (int f = 0; f < nf; ++f) {
    const double dn = d.dot(normals[f]);
    s.front[f] = dn >= 0.0;
    tangent |= !(dn > 0.0 || dn < 0.0);  // 0, or NaN (in neither side for -d): score -d alone
  }
  for (int f = 0; f < nf; ++f) {
    s.parent[f] = f;
    int root = f;
    for (int g : topo.faceNeighbors[f]) {
      if (g < 0 || g > f || s.front[g] != s.front[f]) continue;
      const int r = findRoot(s.parent, g);
      if (r == root) continue;
      s.parent[std::max(r, root)] = std::min(r, root);
      root = std::min(r, root);
    }
    s.parent[f] = root;
  }
  std::fill(s.area.begin(), s.area.end(), 0.0);
  double best = 0.0, bestBack = 0.0;
  for (int f = 0; f < nf; ++f) {
    const int r = findRoot(s.parent, f);
    s.area[r] += areas[f];
    double& side = s.front[f] ? best : bestBack;
    side = std::max(side, s.area[r]);
  }
  *opposite = tangent ? std::numeric_limits<double>::quiet_NaN() : bestBack;
  return best;
}

}  // namespace

std::vector<double> largestFrontComponentArea(const TriMesh& mesh, const MeshTopology& topo,
                                              const std::vector<double>& areas, const std::vector<Vec3>& normals,
                                              const std::vector<Vec3>& dirs, const Progress& progress) {
  const int nf = mesh.numFaces();
  if (static_cast<int>(areas.size()) != nf || static_cast<int>(normals.size()) != nf)
    throw InputError("largestFrontComponentArea: per-face arrays do not match the mesh's " + std::to_string(nf) +
                     " faces");
  std::vector<double> score(dirs.size(), 0.0);
  tbb::enumerable_thread_specific<ComponentScratch> scratch([nf] {
    ComponentScratch s;
    s.front.resize(nf);
    s.parent.resize(nf);
    s.area.resize(nf);
    return s;
  });
  // Antipodal pairs (sampleSymmetricDirections) share one pass.
  const std::vector<int> opposite = oppositeDirections(dirs);
  const std::vector<int> jobs = firstOfEachPair(opposite);
  std::atomic<int> done{0};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, jobs.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    ComponentScratch& s = scratch.local();
    for (size_t k = r.begin(); k != r.end(); ++k) {
      progress.checkCancel();
      const int i = jobs[k], j = opposite[i];
      double back = 0.0;
      score[i] = largestComponentArea(topo, areas, normals, dirs[i], s, &back);
      if (j >= 0) score[j] = std::isnan(back) ? largestComponentArea(topo, areas, normals, dirs[j], s, &back) : back;
      const int finished = done += j >= 0 ? 2 : 1;
      progress.report("direction scores", double(finished) / dirs.size());
    }
  });
  return score;
}

std::vector<int> firstOfEachPair(const std::vector<int>& opposite) {
  std::vector<int> first;
  for (int i = 0; i < static_cast<int>(opposite.size()); ++i)
    if (opposite[i] < 0 || opposite[i] > i) first.push_back(i);
  return first;
}

// Sorting, not a quadratic search: --directions may be large.
std::vector<int> oppositeDirections(const std::vector<Vec3>& unit) {
  const int n = static_cast<int>(unit.size());
  auto less = [](const Vec3& a, const Vec3& b) {
    if (a.x() != b.x()) return a.x() < b.x();
    if (a.y() != b.y()) return a.y() < b.y();
    return a.z() < b.z();
  };
  std::vector<int> order;
  for (int i = 0; i < n; ++i)
    if (unit[i].allFinite()) order.push_back(i);
  // Equal directions stay in index order, so the pairs do not depend on the sort.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return less(unit[a], unit[b]); });
  std::vector<int> opposite(n, -1);
  for (int i : order) {
    if (opposite[i] >= 0) continue;
    const Vec3 target = -unit[i];
    auto it = std::lower_bound(order.begin(), order.end(), target,
                               [&](int a, const Vec3& t) { return less(unit[a], t); });
    for (; it != order.end() && !less(target, unit[*it]); ++it)
      if (*it != i && opposite[*it] < 0) {
        opposite[i] = *it;
        opposite[*it] = i;
        break;
      }
  }
  return opposite;
}

std::vector<Vec3> sampleSymmetricDirections(int count) {
  const int half = (std::max(0, count) + 1) / 2;
  std::vector<Vec3> dirs;
  dirs.reserve(2 * half + 6);
  const double goldenAngle = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < half; ++i) {
    // Equal-area bands of the hemisphere z in (0, 1); no sample on the equator,
    // so d and -d are always distinct.
    const double z = 1.0 - (i + 0.5) / half;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = goldenAngle * i;
    dirs.push_back(Vec3(r * std::cos(phi), r * std::sin(phi), z).normalized());
  }
  for (int i = 0; i < half; ++i) dirs.push_back(-dirs[i]);
  for (int axis = 0; axis < 3; ++axis) {
    dirs.push_back(Vec3::Unit(axis));
    dirs.push_back(-Vec3::Unit(axis));
  }
  return dirs;
}

}  // namespace parting
