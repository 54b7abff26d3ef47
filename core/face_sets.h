// Candidate face sets L_j (Sec 4, 4.1, 5): per sampled direction, the
// edge-connected components of faces satisfying (C1), grown by the
// gamma-relaxation, with the faces that may never lie on a seam marked.
// Every set is one label of the segmentation (Eq. 3: L(f) = {j | f in L_j}).
#pragma once

#include "core/mesh.h"
#include "core/mesh_topology.h"
#include "core/progress.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace parting {

/// Per-entry flags of a candidate set.
enum SetFaceFlag : uint8_t {
  kFlipped = 1,   ///< absorbed by the gamma-relaxation with d.n < 0: violates (C1), deformation must fix it
  kOccluded = 2,  ///< overlaps another face of the same set in the projection along d (Sec 5)
};

/// One candidate set L_j: a direction and the faces that may take its label.
struct CandidateSet {
  Vec3 direction = Vec3::UnitZ();   ///< unit fabrication direction d(L_j), unit-cube frame
  std::vector<int> faces;           ///< sorted face indices
  std::vector<uint8_t> flags;       ///< per entry of `faces`: SetFaceFlag bits
  double area = 0.0;                ///< surface area of the set (unit-cube units)

  /// True when the face at entry i may not carry a seam edge under this label (Eq. 7).
  bool noSeam(size_t i) const { return flags[i] != 0; }
};

struct FaceSetOptions {
  double gamma = 0.05;          ///< Sec 4.1: max projected area of an absorbed complement component (unit-cube units)
  bool deduplicate = true;      ///< drop sets identical to another set (keep the best-fitting direction)
  bool shareOpposite = true;    ///< build -d's sets from d's components (same result; off only to test that)
};

/// (C1) for face f and direction d, decided exactly: true when the sign of
/// d . ((b-a) x (c-a)) over the face's vertex coordinates (and d's), evaluated
/// without round-off, is >= 0. A degenerate face faces every direction.
bool satisfiesC1(const TriMesh& mesh, int f, const Vec3& d);

/// The same exact decision, prepared once for testing many directions: a
/// floating-point filter with a per-face error bound (Shewchuk-style) decides
/// almost every face with one dot product; only near-tangent faces fall back
/// to exact arithmetic. buildCandidateSets uses it for its front faces.
class FrontFaceTest {
 public:
  explicit FrontFaceTest(const TriMesh& mesh);
  /// satisfiesC1(mesh, f, d) for a direction with |d_i| <= 1.
  bool operator()(int f, const Vec3& d) const { return sign(f, d) >= 0; }
  /// The exact sign of d . ((b-a) x (c-a)): -1, 0 (tangent or degenerate) or 1.
  int sign(int f, const Vec3& d) const {
    const double s = d.dot(areaVector_[f]);
    if (s > bound_[f]) return 1;
    if (s < -bound_[f]) return -1;
    return exactSign(f, d);
  }
  /// (b-a) x (c-a) of face f as computed in double precision.
  const Vec3& areaVector(int f) const { return areaVector_[f]; }

 private:
  int exactSign(int f, const Vec3& d) const;

  const TriMesh* mesh_;
  std::vector<Vec3> areaVector_;
  std::vector<double> bound_;  // |computed d.A - exact d.A| is below this for every |d_i| <= 1
};

/// Candidate sets for the given directions, before occlusion marking (only
/// kFlipped is set). `mesh` is the unit-cube mesh (gamma is in its units);
/// directions need not be unit (each set stores the normalized one). Sets come
/// in direction order, then by smallest face; with `deduplicate`, of several
/// identical face lists only the one with the least flipped projected area,
/// then the largest smallest d.n over its own front faces, then the earliest
/// is kept. O(#F) per direction whatever the number of components; directions
/// are processed in parallel and the result does not depend on the thread
/// count. Throws Cancelled if progress.cancel is raised.
std::vector<CandidateSet> buildCandidateSets(const TriMesh& mesh, const MeshTopology& topo,
                                             const std::vector<Vec3>& directions, const FaceSetOptions& options = {},
                                             const Progress& progress = {});

/// buildCandidateSets in steps, for a caller that picks further directions
/// from the first ones' components (Sec 4.3's refinement scores a direction
/// by its largest front component, which building its sets finds anyway):
/// add() the sampled directions, refine from the scores it returns, add() the
/// new ones, finish(). The same sets as one buildCandidateSets call on all
/// the directions in that order.
class CandidateSetBuilder {
 public:
  /// Keeps references to mesh and topo until finish().
  CandidateSetBuilder(const TriMesh& mesh, const MeshTopology& topo, const FaceSetOptions& options = {});
  ~CandidateSetBuilder();
  CandidateSetBuilder(const CandidateSetBuilder&) = delete;
  CandidateSetBuilder& operator=(const CandidateSetBuilder&) = delete;
  /// Builds the sets of `directions`, after those of earlier calls. Returns per
  /// direction the area of its largest edge-connected component of front faces
  /// ((C1) decided exactly; no gamma relaxation). Throws Cancelled.
  std::vector<double> add(const std::vector<Vec3>& directions, const Progress& progress = {});
  /// All sets so far, deduplicated if the options say so; the builder is empty afterwards.
  std::vector<CandidateSet> finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace parting
