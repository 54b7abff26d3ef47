// Support-free 3D printing (Sec 8.5, issue #5 "Print"): the shape is split
// into parts that each print layer by layer without support material.
//   - The labels are directions again, but a face may take direction d when
//     it does not overhang by more than the printer allows (Eq. 17:
//     d.n >= -cos(alpha_hang)); (C2) and (C3) do not apply, so there are no
//     occlusion flags, no gamma relaxation and no deformation.
//   - Seams are priced by Eq. 18 (SeamCost::Planar in core/alpha_expansion.h),
//     which favours seams in planes normal to both sides' directions: flat
//     bases.
//   - Each part becomes a closed piece (core/print_piece.h), printed along whichever of its direction, its
//     caps' normals and its large flat regions' normals needs the least
//     support, and among those rests on the plate with the most area
//     (a cube stands on a face, not on the corner that Eq. 17 also allows);
//     printSupport() measures
//     what would still need support, and `parting check` measures it again
//     from the written files.
#pragma once

#include "core/face_sets.h"
#include "core/mesh.h"
#include "core/mesh_topology.h"
#include "core/parts.h"
#include "core/progress.h"

#include <optional>
#include <string>
#include <vector>

namespace parting {

struct PrintOptions {
  double overhangAngle = 45.0;           ///< Eq. 17's alpha_hang in degrees: how far past vertical a surface may
                                         ///< lean out over the layer below it (--overhang-angle)
  std::optional<double> baseTolerance;   ///< faces this close to the build plate (model units) count as resting
                                         ///< on it, the first layer's thickness; none = 0.2% of the longest side
};

/// Throws InputError("invalid parameter: --overhang-angle ...") for absurd values.
void validatePrintOptions(const PrintOptions& options);

/// The options resolved against the input's longest bounding-box side.
struct PrintSettings {
  double overhangAngle = 45.0;  ///< degrees
  double baseTolerance = 0.0;   ///< model units
  double cosLimit() const;      ///< cos(overhangAngle): a face overhangs when up.n < -cosLimit()
};
PrintSettings resolvePrintOptions(const PrintOptions& options, double longestSide);

/// Eq. 17 per direction: the faces with d.n >= -cos(alpha_hang), and the
/// faces lying on the mesh's lowest plane along d (n within a degree of -d,
/// every vertex within `plateTolerance` of the lowest point), which rest on the
/// build plate when that part is printed along d: a flat-bottomed object is
/// one part. `normals` are unit face normals; all in the unit-cube frame.
/// Sets that hold no face, or the same faces as an earlier one, are dropped.
std::vector<CandidateSet> printCandidateSets(const TriMesh& mesh, const std::vector<Vec3>& normals,
                                             const std::vector<double>& areas, const std::vector<Vec3>& directions,
                                             double overhangAngle, double plateTolerance,
                                             const Progress& progress = {});

/// Build directions a part could stand on: -n for every flat region (faces
/// whose unit normals agree within about a degree) holding at least
/// `minShare` of the surface area, largest first, at most `maxCount`. Uniform
/// samples (Sec 4) almost never hit a flat bottom within the degree that
/// printCandidateSets needs to put it on the plate; these do.
std::vector<Vec3> standingDirections(const std::vector<Vec3>& normals, const std::vector<double>& areas,
                                     double minShare = 0.01, int maxCount = 24);

/// Parts too small to print on their own: fewer faces than this, or less
/// than kMinPrintPartShare of the surface. On scans, Eq. 17 as a hard term
/// leaves single faces whose noisy normals overhang in every neighbour's
/// direction; as parts they close into slivers of no volume.
inline constexpr int kMinPrintPartFaces = 20;
inline constexpr double kMinPrintPartShare = 0.002;

/// Merges every too-small part into the neighbouring part it shares the
/// longest seam with (smallest first, repeated), so its faces print as a
/// small overhang there (printSupport counts it; result.json and the check
/// report it per part as overhang_faces). Parts are renumbered by decreasing
/// face count as extractParts orders them. Returns the number of parts merged.
int mergeSmallParts(const TriMesh& mesh, const MeshTopology& topology, const std::vector<double>& areas,
                    std::vector<Part>& parts, std::vector<int>& facePart);

/// What of a solid printed with +z up needs support.
struct SupportReport {
  double supportArea = 0.0;  ///< area of faces overhanging by more than the angle, not resting on the plate
  int supportFaces = 0;
  double baseArea = 0.0;     ///< area resting on the plate (every vertex within the tolerance of the lowest)
  int islands = 0;           ///< vertices lower than all their neighbours, above the plate: each starts in mid-air
  bool supportFree() const { return supportFaces == 0 && islands == 0; }
};
/// The solid's support needs with `up` as the build direction (need not be unit).
/// `faceNeedsSupport`, when given, gets 1 per face counted in supportFaces
/// (the editor's pieces view marks them).
SupportReport printSupport(const TriMesh& solid, const Vec3& up, const PrintSettings& settings,
                           std::vector<uint8_t>* faceNeedsSupport = nullptr);

}  // namespace parting
