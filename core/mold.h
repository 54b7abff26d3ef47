// Multi-piece molds from the height-field parts (Sec 8.1, `--process mold`).
// Per part, the mold piece starts as the block over the part's surface along
// its direction d: the cavity (the part), walls from the seam edges extruded
// along d, and a planar back the wall thickness above the part's highest point
// (core/height_field_solid.h, moldBlock). Blocks of neighbouring parts whose
// directions converge overlap; the pieces are carved in order of cavity area,
// each losing what the earlier ones sweep through when pulled, so that the
// earlier pieces' paths are clear and the carved faces are shared contact
// faces between the pieces. The piece over the cavity's highest
// point along the pouring direction gets the pour spout: a cylindrical hole
// along its d from that point through its back, cut with CGAL's corefinement
// (Polygon Mesh Processing). Every piece is checked as a solid
// (core/solid_check.h), and the set is checked for removal: can the pieces be
// pulled off the cast one after another (core/removability.h)?
//
// Every other air pocket of the cavity along the pouring direction gets a
// vent: a thin hole the same way (core/mold_vents.h). Registration keys
// (core/mold_keys.h) sit on the carved contact faces: a ball on the earlier
// piece in a groove of the later one.
//
// What this does not make (see README): where neighbouring pieces' walls
// diverge they meet along the seam line only, so there are no contact
// flanges and no keys there; a mold box or clamps hold them.
#pragma once

#include "core/fabrication_frame.h"
#include "core/progress.h"
#include "core/removability.h"
#include "core/solid_check.h"

#include <optional>
#include <vector>

namespace parting {

/// The sweeps that carve later pieces reach this far (fraction of the mold's
/// bbox diagonal) beyond the block they sweep, down and out at the seams:
/// the clearance between carved pieces. 0.01% of the size: far below any
/// machining tolerance, far above float rounding (STL), and above the removal
/// analysis' ray offset (core/removability.h).
constexpr double kSweepLift = 1e-4;

/// A piece that molds less of its part than this share is reported as
/// incomplete (MoldResult::complete).
constexpr double kMinCavityCoverage = 0.99;

/// A cavity face whose centroid is this close (fraction of the mold's bbox
/// diagonal) to its piece's surface still bounds the piece.
constexpr double kCoverageTolerance = 1e-5;

/// Mold parameters; an unset one takes the default named beside it.
struct MoldOptions {
  std::optional<double> wall;        ///< material over a piece's highest cavity point (model units);
                                     ///< none = 5% of the input's longest bounding-box side
  bool spout = true;                 ///< cut a pour spout into one piece
  std::optional<double> spoutRadius; ///< none = 2% of the longest side
  Vec3 pourDirection = Vec3::UnitZ();///< "up" while pouring (input coordinates); the spout sits at the cavity's
                                     ///< highest point along it, in the piece whose direction is closest to it
  bool keys = true;                  ///< registration keys on the contact faces (core/mold_keys.h)
  std::optional<double> keyRadius;   ///< none = a quarter of the wall
  bool vents = true;                 ///< a vent hole at every air pocket but the spout's (core/mold_vents.h)
  std::optional<double> ventRadius;  ///< none = a third of the spout radius
  std::optional<double> clearance;   ///< gap kept between carved pieces (model units, e.g. ~0.2 mm for a printed
                                     ///< mold); none = kSweepLift of the mold's diagonal
  RemovabilityOptions removability;
};

/// MoldOptions with every default filled in for one input.
struct MoldSettings {
  double wall = 0.0, spoutRadius = 0.0;
  bool spout = true;
  bool keys = true;
  double keyRadius = 0.0;
  bool vents = true;
  double ventRadius = 0.0;
  double ventDepth = 0.0;            ///< an air pocket is at least this deep (0.5% of the longest side)
  double clearance = 0.0;            ///< asked gap between carved pieces; 0 = kSweepLift of the mold's diagonal
  Vec3 pourDirection = Vec3::UnitZ();
  RemovabilityOptions removability;
};

/// Throws InputError("invalid parameter: --wall must be ...") for NaN,
/// infinite, zero or negative lengths (wall, spout, key and vent radius,
/// clearance) and a zero pouring direction.
void validateMoldOptions(const MoldOptions& options);

/// The defaults resolved against the input's longest bounding-box side.
MoldSettings resolveMoldOptions(const MoldOptions& options, double longestSide);

struct MoldPiece {
  FabricationFrame frame;   ///< the part's frame (z = direction, origin at its bbox's low corner)
  TriMesh solid;            ///< the piece in INPUT coordinates, rounded to float as STL stores it
  SolidReport solidCheck;   ///< of `solid`
  double backHeight = 0.0;  ///< the back plane's z in the frame (part height + wall)
  bool spout = false;       ///< this piece carries the pour spout
  Vec3 spoutAt = Vec3::Zero();  ///< input coordinates of the cavity point the spout opens at
  std::string spoutProblem; ///< why no spout was cut here although one was asked for (empty = fine)
  std::vector<Vec3> vents;  ///< input coordinates of the air pockets a vent hole opens at in this piece
  int carveRank = 0;        ///< position in the carving order (largest cavity first): the piece lost what the
                            ///< pieces of lower rank sweep through when pulled
  std::string carveProblem; ///< why a carving step failed (empty = fine); the piece then still overlaps
  double clearance = 0.0;   ///< the least margin the earlier pieces' sweeps were grown by: the gap it keeps
                            ///< from them (model units; at least the asked clearance unless a sweep could
                            ///< not be offset, see clearanceProblem)
  double gap = -1.0;        ///< measured on the final solids: the least distance between this piece and the earlier
                            ///< pieces whose path carved it, from the vertices of either to the other's surface,
                            ///< leaving out those within `clearance` of the cast (the parting line, where all
                            ///< neighbours meet); model units, -1 when no such pair was measured
  std::string clearanceProblem;  ///< where `gap` is below the asked clearance (empty = met, or none asked)
  double cavityCoverage = 1.0;  ///< share of its part's area the piece still molds; below kMinCavityCoverage
                                ///< the carving took part of the cavity (an earlier piece's path crosses the
                                ///< part, as at an inside corner between parts) and the mold is incomplete
};

/// A registration key: a ball on the `bump` piece that sits in a groove of the
/// `socket` piece; the groove runs out along the bump piece's direction, so
/// the bump piece (the earlier in the carving order) still slides off.
struct MoldKey {
  int bump = -1, socket = -1;
  Vec3 at = Vec3::Zero();      ///< ball centre, input coordinates, between the two pieces' contact faces
  Vec3 normal = Vec3::Zero();  ///< unit contact normal, from the bump piece into the socket piece
  double radius = 0.0;
};

/// An air pocket (core/mold_vents.h) left without a vent, and why.
struct UnventedPocket {
  Vec3 at = Vec3::Zero();
  std::string why;
};

struct MoldResult {
  MoldSettings settings;
  std::vector<UnventedPocket> unvented;  ///< air pockets no vent opens (empty when every pocket is vented)
  std::vector<MoldPiece> pieces;    ///< in part id order
  std::vector<MoldKey> keys;        ///< the keys made (every one checked: both solids valid, cavities intact)
  int keysLeftOut = 0;              ///< keys placed but left out because a solid or cavity check failed
  std::string keysProblem;          ///< why keys were dropped after the removal check (empty = none were)
  RemovabilityResult removability;

  /// Every piece a valid solid that molds (nearly) all of its part.
  bool complete() const {
    for (const MoldPiece& p : pieces)
      if (!p.solidCheck.ok() || p.cavityCoverage < kMinCavityCoverage) return false;
    return true;
  }
};

/// Builds a piece per part (`parts[i]` in input coordinates, pulled along
/// `directions[i]`), the spout, and the removal analysis against the cast
/// made of the parts themselves. Progress stages "mold: ..."; cancellable.
MoldResult moldParts(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                     const MoldSettings& settings, const Progress& progress = {});

/// The share of `part`'s area whose faces still bound `piece` (their
/// centroids lie on its surface within `tolerance`, model units): less than
/// all of it when carving took away some of the cavity.
double cavityCoverage(const TriMesh& part, const TriMesh& piece, double tolerance);

/// The cast's surface: the parts side by side in one mesh; `owner`, when
/// given, gets each face's part.
TriMesh castSurface(const std::vector<TriMesh>& parts, std::vector<int>* owner = nullptr);

/// The removal analysis of given pieces (input coordinates) around the cast
/// made of `parts` (part i is piece i's cavity). `parting check` runs it on the
/// files.
RemovabilityResult moldRemovability(const std::vector<TriMesh>& pieces, const std::vector<TriMesh>& parts,
                                    const std::vector<Vec3>& directions, const RemovabilityOptions& options,
                                    const Progress& progress = {});

}  // namespace parting
