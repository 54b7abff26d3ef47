// What the renderer draws, as plain data the app fills: one or two meshes
// (original, deformed) with packed per-face data, the parts (colour,
// direction), and the view settings. Every array has a version counter; the
// renderer re-uploads an array only when its version changed (positions and
// indices once per mesh, per-face data when labels or masks change). Set
// versions with newVersion() whenever the data changes.
#pragma once

#include "core/mesh.h"
#include "core/mesh_topology.h"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <vector>

namespace parting {

/// Bits of the packed per-face word (low 16 bits: part index, kNoPart = none).
enum FaceBits : uint32_t {
  kPartMask = 0xFFFFu,
  kNoPart = 0xFFFFu,
  kFaceViolating = 1u << 16,  ///< violates (C1) for its part's direction: d.n < 0
  kFaceNoSeam = 1u << 17,     ///< painted "no seam" (Sec 5.3)
  kFaceNoDeform = 1u << 18,   ///< painted "no deformation" (Sec 5.3)
  kFaceSeam0 = 1u << 19,      ///< edge k of the face (F[f][k] -> F[f][k+1]) is a seam: bit kFaceSeam0 << k
  kFaceHighlight = 1u << 22,  ///< framed by a warning (infeasible constraint)
};

/// One drawable mesh. `mesh` must outlive the frame; identify changes by version.
struct SceneLayer {
  const TriMesh* mesh = nullptr;       ///< positions and faces, input coordinates
  uint64_t geometryVersion = 0;        ///< bump when positions or faces change
  std::vector<uint32_t> faceData;      ///< #F packed FaceBits words (empty = no part, no flags)
  uint64_t faceDataVersion = 0;        ///< bump when faceData changes
  std::vector<float> vertexScalar;     ///< #V heat-map values (displacement length), may be empty
  uint64_t scalarVersion = 0;          ///< bump when vertexScalar changes
  /// Closed and oriented outward (every edge has two faces, positive volume):
  /// seen from outside only front faces show, so the renderer culls the back
  /// faces. Set it with the geometry (isClosedOutward); false draws both sides.
  bool closed = false;
};

/// A part as the viewer shows it.
struct ScenePart {
  Vec3 direction = Vec3::UnitZ();  ///< unit fabrication direction
  Vec3 centroid = Vec3::Zero();    ///< area-weighted centroid, input coordinates
  Vec3 anchor = Vec3::Zero();      ///< arrow origin: the centroid moved to the part's highest point along d
  Eigen::Vector3f color{0.8f, 0.8f, 0.8f};  ///< linear RGB in [0, 1]
};

/// The brush cursor: a circle of `radius` on the surface at `center`.
struct BrushCursor {
  Vec3 center = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  double radius = 0.0;  ///< world units
  bool erase = false;   ///< drawn in a different colour while erasing
};

struct ViewSettings {
  bool flatShading = false;        ///< per-face normals instead of interpolated vertex normals
  bool wireframe = false;          ///< draw every triangle edge
  bool seams = true;               ///< draw edges between different parts as dark lines
  bool arrows = true;              ///< each part's fabrication direction as an arrow
  bool overlays = true;            ///< painted no-seam / no-deform regions
  bool violations = true;          ///< highlight faces violating (C1) for their part
  bool heatMap = false;            ///< colour by per-vertex displacement instead of parts
  float heatMax = 0.0f;            ///< value mapped to the top of the colour scale (0 = max of the data)
  bool showDeformed = false;       ///< draw the deformed layer instead of the original (if present)
  bool showPieces = false;         ///< draw the process's solids (pieces layer) instead (if present)
  float explode = 0.0f;            ///< exploded view, 0..1: parts move out by explode * diagonal/2 along d
  int selectedPart = -1;           ///< highlighted part (others dimmed), -1 = none
  std::optional<Vec3> buildVolume; ///< (C4) box size drawn at the bounding-box minimum, input units
  std::optional<BrushCursor> brush;
  Eigen::Vector3f background{0.16f, 0.17f, 0.19f};  ///< clear colour, linear RGB
};

struct Scene {
  SceneLayer original;
  SceneLayer deformed;              ///< drawn when view.showDeformed and deformed.mesh is set
  std::vector<ScenePart> parts;     ///< indexed by the part bits of faceData
  std::vector<ScenePart> deformedParts;  ///< parts of the deformed layer (same order)
  SceneLayer pieces;                ///< the process's solids (mold pieces, mill stock, print pieces), drawn when
                                    ///< view.showPieces and pieces.mesh is set; part bits = piece index
  std::vector<ScenePart> pieceParts;     ///< per piece: the direction it explodes along, its colour
  ViewSettings view;
};

/// A fresh version number, unique in the process (one atomic counter), so a
/// new layer at a recycled address never matches the renderer's stale copy.
uint64_t newVersion();

/// Packs per-face words: part index, seam bits (edges whose neighbour has
/// another part; boundary edges are not seams), violation bits (d.n <
/// `minFacing` for the part's direction, `normals` per face: 0 for (C1),
/// -cos(overhang angle) for the print process's Eq. 17) and painted masks
/// (may be empty).
std::vector<uint32_t> packFaceData(const MeshTopology& topo, const std::vector<int>& facePart,
                                   const std::vector<ScenePart>& parts, const std::vector<Vec3>& normals,
                                   const std::vector<uint8_t>& noSeam, const std::vector<uint8_t>& noDeform,
                                   double minFacing = 0.0);

/// True if every edge of `mesh` has two faces and its signed volume is
/// positive (normals point out): SceneLayer::closed.
bool isClosedOutward(const TriMesh& mesh, const MeshTopology& topo);

/// Distinct colours for part i (a fixed palette, then golden-ratio hues).
Eigen::Vector3f partColor(int i);

/// Parts for display from a face->part map and per-part directions.
std::vector<ScenePart> makeSceneParts(const TriMesh& mesh, const std::vector<int>& facePart,
                                      const std::vector<Vec3>& directions);

}  // namespace parting
