#include "core/reachability.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

namespace parting {

namespace {

// Material the ball resting at (x, y) leaves over p: the distance from p to
// the ball (0 when p is on or in it).
double gapTo(const DropCutter& cutter, const Vec3& p, const Vec2& xy) {
  const double r = cutter.radius();
  const double tip = cutter.tipHeight(xy.x(), xy.y());
  if (!std::isfinite(tip)) return INFINITY;
  return std::max(0.0, (Vec3(xy.x(), xy.y(), tip + r) - p).norm() - r);
}

// Material the tool leaves over p (unit normal n of its face), as a distance
// from p to the nearest position the ball can take: first the ball tangent
// at p, centred at p + r n -- the only ball touching a smooth surface at p.
// When the surface elsewhere holds that ball up, a ball nearby may still
// come closer (in a faceted concave crease the ball sits in the crease and
// leaves r (sec(phi/2) - 1)), so rings of positions around it are tried,
// stopping at the first within `tolerance`. A distance, not a height: on a
// steep face a small gap is a large height.
double residual(const DropCutter& cutter, const Vec3& p, const Vec3& n, double tolerance) {
  const double r = cutter.radius();
  const Vec2 c = (p + r * n).head<2>();
  if (!std::isfinite(cutter.tipHeight(c.x(), c.y()))) return 0.0;
  double best = gapTo(cutter, p, c);
  // A crease leaves at most about r/4 (a right-angle corner: r (sqrt 2 - 1));
  // a larger gap is a concavity narrower than the tool, and the tangent
  // ball's gap is kept (an upper bound) rather than searching in vain.
  if (best > 0.25 * r) return best;
  for (double ring = r / 16.0; ring <= 0.51 * r && best > tolerance; ring *= 2.0)
    for (int k = 0; k < 8 && best > tolerance; ++k) {
      const double a = (k + 0.5 * (ring > r / 10.0)) * M_PI / 4.0;
      best = std::min(best, gapTo(cutter, p, c + ring * Vec2(std::cos(a), std::sin(a))));
    }
  return best;
}

}  // namespace

Reachability analyzeReachability(const TriMesh& s, const DropCutter& cutter, const ReachabilityOptions& o,
                                 const Progress& progress) {
  const int nf = s.numFaces();
  Reachability out;
  out.faceDepth.assign(nf, 0.0);
  out.faceFraction.assign(nf, 0.0);
  const std::vector<Vec3> normals = faceNormals(s);
  std::atomic<int> done{0};
  const int chunk = 256;
  tbb::parallel_for(0, (nf + chunk - 1) / chunk, [&](int c) {
    progress.checkCancel();
    for (int f = c * chunk; f < std::min(nf, (c + 1) * chunk); ++f) {
      if (normals[f].squaredNorm() == 0.0) continue;  // zero area: nothing to reach
      const Vec3 &a = s.V[s.F[f][0]], &b = s.V[s.F[f][1]], &e = s.V[s.F[f][2]];
      const double longest = std::max({(b - a).norm(), (e - b).norm(), (a - e).norm()});
      // A barycentric grid with k steps per side has (k+1)(k+2)/2 points; the
      // samples are the centres of its k^2 small triangles (none on an edge,
      // where the normal is not the face's).
      int k = std::max(1, static_cast<int>(std::ceil(longest / o.sampleSpacing)));
      k = std::min(k, std::max(1, static_cast<int>(std::sqrt(static_cast<double>(o.maxSamplesPerFace)))));
      int bad = 0, total = 0;
      double depth = 0.0;
      for (int i = 0; i < k; ++i)
        for (int j = 0; i + j < k; ++j)
          for (int up = 0; up < (i + j + 1 < k ? 2 : 1); ++up) {
            // Centre of the small triangle (i, j) (up = 0) or of the inverted one beside it (up = 1).
            const double u = (3 * i + 1 + up) / (3.0 * k), v = (3 * j + 1 + up) / (3.0 * k);
            const Vec3 p = a + u * (b - a) + v * (e - a);
            const double left = residual(cutter, p, normals[f], o.tolerance);
            ++total;
            depth = std::max(depth, left);
            bad += left > o.tolerance;
          }
      out.faceDepth[f] = std::max(0.0, depth);
      out.faceFraction[f] = total > 0 ? static_cast<double>(bad) / total : 0.0;
    }
    progress.report("mill: reach", std::min(1.0, double(++done) * chunk / std::max(1, nf)));
  });
  for (int f = 0; f < nf; ++f) {
    const double area = faceArea(s, f);
    out.area += area;
    out.unreachableArea += area * out.faceFraction[f];
  }
  return out;
}

}  // namespace parting
