// Where a ball-end tool of finite radius cannot reach a part's surface: the
// constraint the paper leaves out (Sec 3.4, "we currently do not consider the
// finite tool size of milling machines"). A point p in the interior of a face
// with unit normal n is touched only by the ball tangent to the face there,
// centred at c = p + r n. Coming down along Z (3-axis), that ball can sit at c
// iff the drop-cutter centre height at c's (x, y) is not above c: otherwise
// the surface elsewhere (the other side of a concavity narrower than the
// tool) holds it up, and p keeps material. How much: the distance from p to
// the nearest ball position the tool can take (the tangent ball lifted until
// free, or a ball resting near it); this "unreachable depth" is what the heat
// map shows. The tool is ideal here (any position); the
// stepover's scallops are a matter of the finishing pass, not of reach.
#pragma once

#include "core/drop_cutter.h"
#include "core/progress.h"

#include <vector>

namespace parting {

struct ReachabilityOptions {
  double tolerance = 0.0;      ///< a point is unreachable when the tool stays farther than this from it (> 0)
  double sampleSpacing = 0.0;  ///< distance between sample points on a face (> 0); every face gets >= 1
  int maxSamplesPerFace = 256; ///< cap per face (large faces are sampled more coarsely)
};

struct Reachability {
  std::vector<double> faceDepth;     ///< per face: largest unreachable depth over its samples (0 = reached everywhere)
  std::vector<double> faceFraction;  ///< per face: fraction of its samples that are unreachable
  double unreachableArea = 0.0;      ///< sum of face area x unreachable fraction, model units^2
  double area = 0.0;                 ///< total surface area
};

/// Samples every face of `surface` (frame coordinates, z up; the same mesh
/// `cutter` was built on) on a barycentric grid of about `sampleSpacing` and
/// tests each sample's tangent ball. Progress stage "mill: reach"; cancellable.
Reachability analyzeReachability(const TriMesh& surface, const DropCutter& cutter, const ReachabilityOptions& options,
                                 const Progress& progress = {});

}  // namespace parting
