// `parting check`: the independent verifier of an output directory. It reads
// only the files (result.json, labels.txt, deformed.obj, part_NN.obj/.stl) and
// the input mesh, and tests every constraint of Sec 3 on the *written*
// geometry, trusting none of the counts in result.json:
//   C1 (Sec 3)   every face of a part satisfies d.n >= 0,
//   C2 (Sec 3)   no two faces of a part overlap in the projection along d
//                (with C1 this makes the part a height field, Lipman [Lip13]),
//   C3 (Eq. 4)   across every seam edge, each side's tangent (Eq. 2) is not
//                against the other side's direction (only with "shell": true),
//   C4 (Sec 3.2) every part fits the build volume for some rotation about d,
// plus the bookkeeping: labels.txt covers the input, each part is one
// edge-connected piece, and the deformed mesh stays close to the input.
// The lower-level checks work on in-memory meshes, so the pipeline and the
// tests call them directly.
#pragma once

#include "core/mesh.h"
#include "core/progress.h"

#include <nlohmann/json.hpp>

#include <array>
#include <string>
#include <vector>

namespace parting {

struct CheckOptions {
  int hausdorffSamples = 200000;  ///< points sampled on each surface for the deviation (plus all its vertices)
  double c1Tolerance = 1e-9;      ///< C1, relative: a face passes when d.n >= -tol*|n| (n unnormalized)
  double c3Tolerance = 1e-9;      ///< C3, absolute on unit vectors: a seam passes when d.t >= -tol
  double c4Tolerance = 1e-9;      ///< C4, relative: an extent e passes when e <= (1 + tol) * limit
  bool hausdorff = true;          ///< compute the deviation (the most expensive check)
  double maxDeviation = 0.05;     ///< deviation fails above this fraction of the input's bbox diagonal
};

/// One verdict. `detail` says where and why (part id, face index, coordinates).
struct CheckItem {
  std::string name;    ///< "C1", "C2", "C3", "C4", "labels", "connected", "deviation", "files"
  bool ok = true;      ///< passed (or not applicable)
  std::string detail;  ///< one line: counts, first/worst offender with coordinates
  int violations = 0;  ///< number of offending faces / pairs / edges / lines (0 when ok)
  bool skipped = false;  ///< not applicable to this output (C3 without shell, C4 without build volume)
};

/// The per-part verdicts, in the order C1, C2, C3, C4, connected.
struct PartCheck {
  int id = -1;                  ///< part id from result.json
  int faces = 0;                ///< faces in the part file (as read, not as claimed)
  std::vector<CheckItem> items;
};

struct CheckReport {
  bool ok = false;               ///< every item passed
  std::vector<CheckItem> global; ///< files, labels, deviation
  std::vector<PartCheck> parts;
  double hausdorff = -1.0;       ///< symmetric sampled Hausdorff distance as a fraction of the input bbox diagonal; -1 = not computed

  /// Number of failed items.
  int problems() const;
  /// {"format": "parting-check", "version": 1, "ok", "problems", "hausdorff", "global": [...], "parts": [...]}.
  nlohmann::json toJson() const;
  /// Human-readable: one row per part, the global rows, the failure details, then "OK" or "FAILED: n problems".
  std::string toTable() const;
};

/// Verifies the output directory `outDir` written for `inputPath` (empty: the
/// path recorded in result.json's "input.path"). Never throws
/// for a broken directory: every problem becomes a failed item with its reason.
/// Throws Cancelled if progress is cancelled.
CheckReport checkOutputDirectory(const std::string& inputPath, const std::string& outDir,
                                 const CheckOptions& options = {}, const Progress& progress = {});

/// C1 (Sec 3): every face has d.n >= -tol*|n| with n = (b-a)x(c-a). A face
/// leaning back by any visible amount is a fold and fails; d.n == 0 passes.
/// The detail names the count and the worst face (index, centroid, d.n/|n|).
CheckItem checkC1(const TriMesh& part, const Vec3& d, double tol = 1e-9);

/// C2 (Sec 3): no two faces overlap with positive area when projected along d
/// (makeFrame(d), exact predicates of core/overlap.h). Detail: count, first pair.
/// A face with |d.n| <= tol |n| (C1's round-off tolerance) is vertical: its
/// projection has zero area and overlaps nothing. The exact test would judge
/// the rounding of its sliver instead (a CAD side face with a direction in its
/// plane up to 1e-17 "overlapped" its neighbours).
CheckItem checkC2(const TriMesh& part, const Vec3& d, double tol = 1e-9);

/// An edge present in two part files (vertices matched by exact coordinates).
/// Side s has face `face[s]` of part `part[s]` whose edge `corner[s]` runs
/// F[corner] -> F[corner+1] in that face's winding order.
struct PartSeam {
  std::array<int, 2> part{};
  std::array<int, 2> face{};
  std::array<int, 2> corner{};
  bool nonManifold = false;  ///< the edge has more than two faces in total
};

/// Seam edges between different parts. Edges of one part and open mesh
/// boundaries are not seams. O(total faces) expected (hashing).
std::vector<PartSeam> findPartSeams(const std::vector<TriMesh>& parts);

/// Eq. 2: unit tangent of edge `corner` of face f, in f's plane, orthogonal to
/// the edge, pointing away from f; zero for a degenerate face.
Vec3 seamTangent(const TriMesh& mesh, int f, int corner);

/// C3 via Eq. 4 on the given seams: for a seam between f (part k) and g (part l),
/// d_l.t_f >= -tol and d_k.t_g >= -tol. A violating edge counts against both
/// parts. Returns one item per part (index = position in `parts`).
std::vector<CheckItem> checkC3(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                               const std::vector<PartSeam>& seams, double tol = 1e-9);
/// Convenience: findPartSeams + the above.
std::vector<CheckItem> checkC3(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                               double tol = 1e-9);

/// Result of fitting a part into a cuboid build volume.
struct BoxFit {
  bool fits = false;
  double angle = 0.0;       ///< rotation about d (radians, from makeFrame(d).u) of a fitting placement
  Vec3 extent = Vec3::Zero();  ///< extents (along the rotated u, v, and d) at `angle` (best found if none fits)
};

/// C4 geometry: can the points be rotated about d so that their extents along
/// (u, v, d) are <= volume (X, Y, Z) * (1 + tol)? Exact up to round-off: the
/// widths along u and v are piecewise sinusoids in the angle whose pieces
/// change only at hull-edge orientations (rotating calipers), and each piece's
/// feasible sub-interval is solved in closed form. Note that a fit need not
/// have a hull edge flush with a side (a long stick fits diagonally), so only
/// testing those orientations would be wrong.
BoxFit fitBuildVolume(const std::vector<Vec3>& points, const Vec3& d, const Vec3& volume, double tol = 1e-9);

/// C4 (Sec 3.2) for one part: the part's vertices fit `volume` = (X, Y, Z) with Z along d.
CheckItem checkC4(const TriMesh& part, const Vec3& d, const Vec3& volume, double tol = 1e-9);

/// Each part is one edge-connected component (edges by vertex ids of the file).
CheckItem checkConnected(const TriMesh& part);

/// Symmetric sampled Hausdorff distance (absolute units): max over `samples`
/// area-weighted random points and all vertices of each mesh of the distance
/// to the other mesh (CGAL AABB tree closest points). Deterministic: a fixed
/// seed and per-sample streams, so the result is independent of the thread
/// count. 0 for two empty meshes, +infinity when only one is empty.
double hausdorffDistance(const TriMesh& a, const TriMesh& b, int samples = 200000);

}  // namespace parting
