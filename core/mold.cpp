#include "core/mold.h"

#include "core/cgal_mesh.h"
#include "core/errors.h"
#include "core/footprint_offset.h"
#include "core/height_field_solid.h"
#include "core/mesh_boolean.h"
#include "core/mesh_io.h"
#include "core/mold_keys.h"
#include "core/mold_vents.h"
#include "core/solid_query.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

namespace parting {

namespace {

void requireLength(const std::optional<double>& v, const char* what) {
  if (v && !(std::isfinite(*v) && *v > 0.0 && *v < 1e12))
    throw InputError(std::string("invalid parameter: ") + what + " must be a positive length (model units)");
}

}  // namespace

double cavityCoverage(const TriMesh& part, const TriMesh& piece, double tolerance) {
  using Simple = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Triangle = Simple::Triangle_3;
  using Primitive = CGAL::AABB_triangle_primitive<Simple, std::vector<Triangle>::const_iterator>;
  std::vector<Triangle> triangles;
  const auto point = [](const Vec3& p) { return Simple::Point_3(p.x(), p.y(), p.z()); };
  for (const Face& t : piece.F) triangles.emplace_back(point(piece.V[t[0]]), point(piece.V[t[1]]), point(piece.V[t[2]]));
  if (triangles.empty()) return 0.0;
  CGAL::AABB_tree<CGAL::AABB_traits<Simple, Primitive>> tree(triangles.cbegin(), triangles.cend());
  tree.accelerate_distance_queries();
  double covered = 0.0, total = 0.0;
  for (int f = 0; f < part.numFaces(); ++f) {
    const double a = faceArea(part, f);
    const Vec3 c = (part.V[part.F[f][0]] + part.V[part.F[f][1]] + part.V[part.F[f][2]]) / 3.0;
    total += a;
    if (tree.squared_distance(point(c)) <= tolerance * tolerance) covered += a;
  }
  return total > 0.0 ? covered / total : 1.0;
}

namespace {

// The spout or a vent: a hole along the piece's direction from the cavity
// point `at` (frame coordinates) through the back. Its bottom sits below the
// cavity everywhere within the radius, in the cast, so the hole opens into the cavity.
std::optional<TriMesh> cutHole(const TriMesh& block, const TriMesh& surface, const Vec3& at, double radius,
                                double backZ, std::string* problem) {
  double lowest = at.z();
  for (const Vec3& p : surface.V)
    if ((p.head<2>() - at.head<2>()).norm() <= 1.5 * radius) lowest = std::min(lowest, p.z());
  return meshDifference(block, cylinder(at.x(), at.y(), radius, lowest - radius, backZ + radius), problem);
}

// The part surface (frame coordinates) moved by `by` down and, at its
// boundary, outward in the plane. A sweep built on it contains the block over
// the part with a margin, and no longer shares the seam edges exactly with the
// neighbouring blocks: such exact contacts (a seam edge lying in a sweep's
// wall plane) crash CGAL 5.5's corefinement.
TriMesh grownSurface(const TriMesh& surface, double by) {
  TriMesh out = surface;
  std::vector<Vec2> outward(surface.V.size(), Vec2::Zero());
  // A boundary edge a->b has the footprint on its left (outer loops run
  // counter-clockwise, holes clockwise), so its right normal points out.
  for (const auto& [a, b] : boundaryEdges(surface)) {
    const Vec2 e = (surface.V[b] - surface.V[a]).head<2>();
    if (e.norm() <= 0.0) continue;
    const Vec2 right = Vec2(e.y(), -e.x()).normalized();
    outward[a] += right, outward[b] += right;
  }
  for (size_t v = 0; v < surface.V.size(); ++v) {
    out.V[v].z() -= by;
    if (outward[v].norm() < 1e-12) continue;
    // Sharp corners move farther so that both edges' offsets reach `by`.
    const Vec2 n = outward[v].normalized();
    out.V[v].head<2>() += by / std::max(0.25, 0.5 * outward[v].norm()) * n;
  }
  return out;
}

// A piece's block extended along its direction past the whole mold (`lo`,
// `hi`: the mold's bounding box) and grown by `margin` (grownSurface): what
// the piece sweeps through on its way out, with a margin.
struct Sweep {
  TriMesh mesh;
  std::array<Vec3, 2> box;
  std::string problem; ///< empty when it is a valid solid that corefinement may use
  double grown = 0.0;   ///< the margin it was grown by
  std::string offsetProblem;  ///< why the footprint offset was not used (asked clearance only; empty = it was)
};

// With an asked clearance the footprint is offset (core/footprint_offset.h):
// a valid sweep whatever the seam's shape, the clearance kept across its
// walls and below the surface (measureGaps checks the result). Without one,
// and where the offset fails, the boundary vertices move out (grownSurface):
// enough for the default hair's breadth, which only has to keep the
// corefinement off exact contacts.
std::vector<Sweep> makeSweeps(const std::vector<TriMesh>& surfaces, const std::vector<MoldPiece>& pieces,
                              const std::vector<char>& validBlock, const Vec3& lo, const Vec3& hi, double wall,
                              double margin, bool offsetFootprint) {
  std::vector<Sweep> sweeps(surfaces.size());
  const Vec3 corner[2] = {lo, hi};
  for (size_t i = 0; i < surfaces.size(); ++i) {
    const FabricationFrame& f = pieces[i].frame;
    double top = pieces[i].backHeight;
    for (int k = 0; k < 8; ++k)
      top = std::max(top, f.toFrame(Vec3(corner[k & 1].x(), corner[(k >> 1) & 1].y(), corner[k >> 2].z())).z());
    Sweep& s = sweeps[i];
    if (!validBlock[i]) {
      s.problem = "its block is not a valid solid";
      continue;
    }
    if (offsetFootprint) {
      // Lowered by the margin too: the gap is the same below the seam (a
      // hair's breadth there makes slivers the float rounding folds).
      if (const auto grown = offsetFootprintSurface(surfaces[i], margin, margin, &s.offsetProblem)) {
        s.mesh = moldBlock(*grown, top + wall);
        s.grown = margin;
        for (Vec3& p : s.mesh.V) p = f.toInput(p);
        s.box = boundingBox(s.mesh);
        const SolidReport check = checkSolid(s.mesh);
        if (check.ok()) continue;
        s.offsetProblem = "its offset sweep is not a valid solid (" + check.problem + ")";
      }
    }
    // Growing can fold the surface where its boundary loops run closer than
    // the margin; a smaller margin may not.
    for (const double grow : {margin, 0.5 * margin, 0.25 * margin}) {
      s.mesh = moldBlock(grownSurface(surfaces[i], grow), top + wall);
      s.grown = grow;
      for (Vec3& p : s.mesh.V) p = f.toInput(p);
      s.box = boundingBox(s.mesh);
      const SolidReport check = checkSolid(s.mesh);
      s.problem = check.ok() ? "" : "its sweep is not a valid solid (" + check.problem + ")";
      if (check.ok()) break;
    }
  }
  return sweeps;
}

bool boxesOverlap(const std::array<Vec3, 2>& a, const std::array<Vec3, 2>& b) {
  return (a[0].array() <= b[1].array()).all() && (b[0].array() <= a[1].array()).all();
}

// `block` minus the sweeps of the pieces `earlier`, its short cut edges
// collapsed. On a failed difference, `problem` says which and the block keeps
// what was cut so far. With `checkEachCut`, a cut whose result (rounded to
// float, as it is written) is not a valid solid is left out and said so, and
// the carving goes on with the next sweep: the last resort when every margin
// gave an invalid piece, so that no emitted solid fails its check. A cut that
// leaves nothing is kept: the piece lies wholly in that path (an inside
// corner), which must be reported as such, not hidden by an uncut block.
TriMesh carve(TriMesh block, const std::vector<int>& earlier, const std::vector<Sweep>& sweeps, double diagonal,
              const Progress& progress, std::string* problem, bool checkEachCut = false) {
  constexpr double kShortEdge = 1e-6;  // fraction of the diagonal: shorter cut edges are artefacts
  for (const int i : earlier) {
    progress.checkCancel();
    if (!boxesOverlap(boundingBox(block), sweeps[i].box)) continue;
    if (!sweeps[i].problem.empty()) {
      *problem = "not carved clear of piece " + std::to_string(i) + ": " + sweeps[i].problem;
      continue;
    }
    std::string why;
    std::optional<TriMesh> rest = meshDifference(block, sweeps[i].mesh, &why);
    if (!rest) {
      *problem = "not carved clear of piece " + std::to_string(i) + ": " + why;
      break;
    }
    // The difference's exact vertices rounded to double can coincide: the
    // next corefinement would get zero-length edges, on which CGAL 5.5
    // crashes (fertility with --clearance). Collapse them after every cut.
    TriMesh cut = collapseShortEdges(*rest, kShortEdge * diagonal);
    if (checkEachCut && !cut.F.empty()) {  // a block cut away whole (an inside corner) stays cut away
      const SolidReport check = checkSolid(roundedToFloat(cut));
      if (!check.ok()) {
        *problem = "not carved clear of piece " + std::to_string(i) + ": the cut would leave an invalid solid (" +
                   check.problem + ")";
        continue;
      }
    } else if (firstDegenerateFace(cut) >= 0) {
      *problem = "not carved clear of piece " + std::to_string(i) + ": the cut leaves zero-area faces";
      break;
    }
    block = std::move(cut);
  }
  return block;
}


}  // namespace

void validateMoldOptions(const MoldOptions& o) {
  requireLength(o.wall, "--wall");
  requireLength(o.spoutRadius, "--spout-radius");
  requireLength(o.keyRadius, "--key-radius");
  requireLength(o.ventRadius, "--vent-radius");
  requireLength(o.clearance, "--clearance");
  if (!o.pourDirection.allFinite() || o.pourDirection.norm() < 1e-12)
    throw InputError("invalid parameter: --pour-direction must be a non-zero vector X,Y,Z");
  if (o.removability.samplesPerPiece < 1 || o.removability.samplesPerPiece > 10000000)
    throw InputError("invalid parameter: removability samples per piece must be in [1, 1e7]");
}

MoldSettings resolveMoldOptions(const MoldOptions& o, double longestSide) {
  const double size = longestSide > 0.0 ? longestSide : 1.0;
  MoldSettings s;
  s.wall = o.wall.value_or(0.05 * size);
  s.spout = o.spout;
  s.spoutRadius = o.spoutRadius.value_or(0.02 * size);
  s.keys = o.keys;
  s.keyRadius = o.keyRadius.value_or(0.25 * s.wall);
  s.vents = o.vents;
  s.ventRadius = o.ventRadius.value_or(s.spoutRadius / 3.0);
  s.ventDepth = 0.005 * size;
  s.clearance = o.clearance.value_or(0.0);
  s.pourDirection = o.pourDirection.normalized();
  s.removability = o.removability;
  return s;
}

TriMesh castSurface(const std::vector<TriMesh>& parts, std::vector<int>* owner) {
  TriMesh cast;
  for (int i = 0; i < static_cast<int>(parts.size()); ++i) {
    const int base = cast.numVertices();
    cast.V.insert(cast.V.end(), parts[i].V.begin(), parts[i].V.end());
    for (const Face& t : parts[i].F) cast.F.push_back({t[0] + base, t[1] + base, t[2] + base});
    if (owner) owner->insert(owner->end(), parts[i].F.size(), i);
  }
  return cast;
}

RemovabilityResult moldRemovability(const std::vector<TriMesh>& pieces, const std::vector<TriMesh>& parts,
                                    const std::vector<Vec3>& directions, const RemovabilityOptions& options,
                                    const Progress& progress) {
  std::vector<int> owner;
  const TriMesh cast = castSurface(parts, &owner);
  return analyzeRemovability(pieces, directions, cast, owner, options, progress);
}

namespace {

// A vent only helps where its hole rises: its piece's direction within 60
// degrees of the pouring direction.
constexpr double kVentMinRise = 0.5;

// Each vent is one corefinement of its block: a noisy scan's many tiny
// pockets are capped (the rest are reported unvented).
constexpr int kMaxVents = 32;

// The holes of one piece: the spout's and the vents' cavity points.
struct Holes {
  bool spout = false;
  Vec3 spoutAt = Vec3::Zero();
  std::vector<Vec3> vents;
};

// The spout at the cast's highest point along the pouring direction, in
// that point's part; a vent at every other air pocket, in the part meeting
// it whose direction rises most (none, and why, where no part's does).
std::vector<Holes> planHoles(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                             const MoldSettings& settings, MoldResult& r) {
  std::vector<Holes> holes(parts.size());
  const Vec3& up = settings.pourDirection;
  int spoutPart = -1;
  Vec3 spoutAt = Vec3::Zero();
  double highest = -1e300;
  if (settings.spout)
    for (size_t i = 0; i < parts.size(); ++i)
      for (const Vec3& p : parts[i].V)
        if (up.dot(p) > highest) highest = up.dot(p), spoutPart = static_cast<int>(i), spoutAt = p;
  if (spoutPart >= 0) holes[spoutPart].spout = true, holes[spoutPart].spoutAt = spoutAt;
  if (!settings.vents) return holes;
  int planned = 0;
  for (const AirPocket& pocket : airPockets(parts, up, settings.ventDepth)) {
    if (spoutPart >= 0 && (pocket.at - spoutAt).norm() <= settings.spoutRadius) continue;  // the spout vents it
    if (planned == kMaxVents) {
      r.unvented.push_back({pocket.at, "more than " + std::to_string(kMaxVents) + " air pockets: the highest are vented"});
      continue;
    }
    int best = -1;
    for (const int i : pocket.parts)
      if (best < 0 || directions[i].dot(up) > directions[best].dot(up)) best = i;
    if (best < 0 || directions[best].dot(up) < kVentMinRise) {
      char why[96];
      std::snprintf(why, sizeof why, "no piece there opens upwards (best d.up = %.2f)",
                    best < 0 ? 0.0 : directions[best].dot(up));
      r.unvented.push_back({pocket.at, why});
      continue;
    }
    holes[best].vents.push_back(pocket.at);
    ++planned;
  }
  return holes;
}

// The block over each part (input coordinates) with its spout and vent holes;
// fills each piece's frame, back height and problems, and the blocks'
// bounding box.
std::vector<TriMesh> buildBlocks(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                                 const MoldSettings& settings, const Progress& progress, MoldResult& r,
                                 std::vector<TriMesh>& surfaces, Vec3& lo, Vec3& hi) {
  const int count = static_cast<int>(parts.size());
  const std::vector<Holes> holes = planHoles(parts, directions, settings, r);
  std::vector<TriMesh> blocks(count);
  surfaces.assign(count, {});
  lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (int i = 0; i < count; ++i) {
    progress.checkCancel();
    MoldPiece& piece = r.pieces[i];
    piece.frame = fabricationFrame(parts[i], directions[i]);
    surfaces[i] = toFrame(parts[i], piece.frame);
    piece.backHeight = piece.frame.extent.z() + settings.wall;
    TriMesh block = moldBlock(surfaces[i], piece.backHeight);
    // CGAL's corefinement needs valid solids (it may crash on degenerate faces).
    const SolidReport valid = checkSolid(block);
    if (!valid.ok()) piece.carveProblem = "block is not a valid solid (" + valid.problem + "), not cut";
    if (holes[i].spout) {
      piece.spoutAt = holes[i].spoutAt;
      if (!valid.ok()) {
        piece.spoutProblem = piece.carveProblem;
      } else if (auto cut = cutHole(block, surfaces[i], piece.frame.toFrame(piece.spoutAt), settings.spoutRadius,
                                    piece.backHeight, &piece.spoutProblem)) {
        block = std::move(*cut);
        piece.spout = true;
      }
    }
    for (const Vec3& at : holes[i].vents) {
      progress.checkCancel();
      std::string why = piece.carveProblem;
      std::optional<TriMesh> cut;
      if (why.empty()) cut = cutHole(block, surfaces[i], piece.frame.toFrame(at), settings.ventRadius, piece.backHeight, &why);
      if (!cut) {
        r.unvented.push_back({at, "the vent hole could not be cut: " + why});
        continue;
      }
      block = std::move(*cut);
      piece.vents.push_back(at);
    }
    for (Vec3& p : block.V) p = piece.frame.toInput(p), lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    blocks[i] = std::move(block);
  }
  return blocks;
}

// The carving order: largest cavity first, pieces the cast blocks (faces not
// ray-accessible along their direction, Sec 9.1) last: they can never come
// off, and carved last they stand in no other piece's way.
std::vector<int> carvingOrder(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                              const std::vector<TriMesh>& blocks, const MoldSettings& settings,
                              const Progress& progress) {
  const int count = static_cast<int>(parts.size());
  std::vector<char> castBlocked(count, 0);
  for (const Blocking& b : moldRemovability(blocks, parts, directions, settings.removability, progress).blocking)
    if (b.by < 0) castBlocked[b.piece] = 1;
  std::vector<double> area(count, 0.0);
  for (int i = 0; i < count; ++i)
    for (int f = 0; f < parts[i].numFaces(); ++f) area[i] += faceArea(parts[i], f);
  std::vector<int> order(count);
  for (int i = 0; i < count; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return castBlocked[a] != castBlocked[b] ? castBlocked[a] < castBlocked[b] : area[a] > area[b];
  });
  return order;
}

// A vent is cut into its own piece's block before carving; a neighbour that
// keeps material over the hole's column (carved first, its block reaching
// there) closes it. Such vents are reported unvented, as `parting check`
// would find them closed.
void dropCoveredVents(MoldResult& r) {
  std::vector<std::unique_ptr<SolidQuery>> queries(r.pieces.size());
  for (size_t i = 0; i < r.pieces.size(); ++i) {
    MoldPiece& piece = r.pieces[i];
    std::vector<Vec3> open;
    for (const Vec3& at : piece.vents) {
      const Vec3 q = at + 0.5 * r.settings.wall * piece.frame.z;
      int cover = -1;
      for (size_t j = 0; j < r.pieces.size() && cover < 0; ++j) {
        if (j == i || !r.pieces[j].solidCheck.ok()) continue;
        if (!queries[j]) queries[j] = std::make_unique<SolidQuery>(r.pieces[j].solid);
        if (queries[j]->near(q, 0.0) && queries[j]->contains(q)) cover = static_cast<int>(j);
      }
      if (cover < 0) open.push_back(at);
      else r.unvented.push_back({at, "piece " + std::to_string(cover) + " covers the vent hole"});
    }
    piece.vents = std::move(open);
  }
}

std::vector<TriMesh> pieceSolids(const std::vector<MoldPiece>& pieces) {
  std::vector<TriMesh> out;
  for (const MoldPiece& p : pieces) out.push_back(p.solid);
  return out;
}

bool lessRemovable(const RemovabilityResult& a, const RemovabilityResult& b) {
  return (b.removable && !a.removable) || a.stuck.size() > b.stuck.size();
}

// Registration keys on the carved pieces (core/mold_keys.h). A key is made
// so that its bump piece still slides off; the removal analysis on the keyed
// pieces confirms that nothing else got in the way (a ball can reach into a
// third piece's path). When the keyed mold comes apart less well, the pairs
// of the pieces that got stuck get no keys and the keys are made again; if
// that does not help either, the pieces stay as carved and the result says why.
void addKeys(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions, const MoldSettings& settings,
             double diagonal, const Progress& progress, MoldResult& r) {
  const std::vector<MoldPiece> carved = r.pieces;
  const RemovabilityResult unkeyed = r.removability;
  KeyPlacement placement;
  for (int attempt = 0; attempt < 2; ++attempt) {
    r.pieces = carved;
    r.keys = addRegistrationKeys(r.pieces, parts, settings.keyRadius, kCoverageTolerance * diagonal, &r.keysLeftOut,
                                 placement, progress);
    if (r.keys.empty()) return;
    RemovabilityResult keyed = moldRemovability(pieceSolids(r.pieces), parts, directions, settings.removability, progress);
    if (!lessRemovable(keyed, unkeyed)) {
      r.removability = std::move(keyed);
      return;
    }
    const auto newlyStuck = [&](int i) {
      return std::count(keyed.stuck.begin(), keyed.stuck.end(), i) && !std::count(unkeyed.stuck.begin(), unkeyed.stuck.end(), i);
    };
    const size_t excluded = placement.excludedPairs.size();
    for (const MoldKey& k : r.keys)
      if (newlyStuck(k.bump) || newlyStuck(k.socket)) placement.excludedPairs.emplace_back(k.bump, k.socket);
    if (placement.excludedPairs.size() == excluded) break;  // a third piece got stuck: the same keys again would not help
  }
  r.keysProblem = "keys left out: with them the pieces would come apart less well";
  r.keys.clear();
  r.pieces = carved;
  r.removability = unkeyed;
}

// The gap between each piece and the earlier pieces whose path carved it, on
// the final solids: the least distance from the vertices of either to the
// other's surface, leaving out the vertices within the piece's clearance of
// the cast: along the parting line every two neighbouring pieces meet (that
// is where the mold closes), and the clearance is about the faces they slide
// along. The sweeps keep the clearance across their walls and below the
// surface; between vertices, where a seam drops steeply, or where a footprint
// could not be offset, the true distance is smaller, and an asked clearance
// that is not met is reported (`clearanceProblem`).
struct CarvedBy {
  int piece = -1;
  std::string offsetProblem;  ///< why that piece's footprint could not be offset (empty = it was, or none asked)
};

void measureGaps(const std::vector<TriMesh>& parts, const std::vector<std::vector<CarvedBy>>& carvedBy, double asked,
                 MoldResult& r) {
  const SolidQuery cast(castSurface(parts, nullptr));
  std::vector<std::unique_ptr<SolidQuery>> queries(r.pieces.size());
  const auto query = [&](int i) -> const SolidQuery& {
    if (!queries[i]) queries[i] = std::make_unique<SolidQuery>(r.pieces[i].solid);
    return *queries[i];
  };
  for (size_t j = 0; j < r.pieces.size(); ++j) {
    MoldPiece& piece = r.pieces[j];
    piece.clearanceProblem.clear();
    for (const auto& [e, offsetProblem] : carvedBy[j]) {
      if (piece.solid.F.empty() || r.pieces[e].solid.F.empty()) continue;
      double least = std::numeric_limits<double>::infinity();
      Vec3 at = Vec3::Zero();
      for (const auto& [from, to] : {std::pair<int, int>{static_cast<int>(j), e}, {e, static_cast<int>(j)}})
        for (const Vec3& p : r.pieces[from].solid.V) {
          const double d = query(to).distance(p);
          if (d < least && cast.distance(p) >= piece.clearance) least = d, at = p;
        }
      if (!std::isfinite(least)) continue;  // they meet only along the parting line
      if (piece.gap < 0.0 || least < piece.gap) piece.gap = least;
      if (asked > 0.0 && least < 0.99 * asked && piece.clearanceProblem.empty()) {
        char text[160];
        std::snprintf(text, sizeof text, "only %.3g from piece %d near (%.4g, %.4g, %.4g), less than the clearance %.3g",
                      least, e, at.x(), at.y(), at.z(), asked);
        piece.clearanceProblem = text;
        if (!offsetProblem.empty()) piece.clearanceProblem += " (its footprint could not be offset: " + offsetProblem + ")";
      }
    }
  }
}

}  // namespace

MoldResult moldParts(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                     const MoldSettings& settings, const Progress& progress) {
  MoldResult r;
  r.settings = settings;
  const int count = static_cast<int>(parts.size());
  r.pieces.resize(count);
  std::vector<TriMesh> surfaces;
  Vec3 lo, hi;
  const std::vector<TriMesh> blocks = buildBlocks(parts, directions, settings, progress, r, surfaces, lo, hi);
  progress.report("mold: pieces", 0.1);

  // Where the blocks of parts with converging directions overlap, the
  // material can belong to one piece only. In the carving order each piece
  // keeps what no earlier piece sweeps through on its way out (its block
  // extended along its direction past the whole mold). Then every earlier
  // piece's path is clear of the later ones, so the pieces come off in this
  // order unless the cast itself is in a piece's way. A carving that leaves a
  // piece invalid once rounded to float (slivers where the sweep meets a
  // smooth seam at a grazing angle) is redone with a larger margin; the
  // margin a piece got is its clearance.
  const std::vector<int> order = carvingOrder(parts, directions, blocks, settings, progress);
  // Read before carving sets the pieces' carve problems: a piece whose sweep
  // was skipped still has a valid block, and its own sweep is still usable.
  std::vector<char> validBlock(count);
  for (int i = 0; i < count; ++i) validBlock[i] = r.pieces[i].carveProblem.empty();
  const double diagonal = (hi - lo).norm();
  // An asked clearance is a least gap: a retry widens it (and says so in the
  // piece's clearance). Never below the default margin, which keeps the
  // corefinement off exact contacts and the removal rays' offset clear.
  const bool asked = settings.clearance > 0.0;
  const double base = std::max(settings.clearance, kSweepLift * diagonal);
  const double margins[] = {base, (asked ? 2 : 4) * base, (asked ? 4 : 16) * base};
  std::vector<std::vector<Sweep>> sweeps(std::size(margins));
  std::vector<std::vector<CarvedBy>> carvedBy(count);  // the earlier pieces whose sweep reached each block
  for (int rank = 0; rank < count; ++rank) {
    const int j = order[rank];
    MoldPiece& piece = r.pieces[j];
    piece.carveRank = rank;
    const std::vector<int> earlier(order.begin(), order.begin() + rank);
    const std::string blockProblem = piece.carveProblem;
    for (size_t attempt = 0; attempt < std::size(margins); ++attempt) {
      if (sweeps[attempt].empty())
        sweeps[attempt] = makeSweeps(surfaces, r.pieces, validBlock, lo, hi, settings.wall, margins[attempt], asked);
      // A sweep that could not be used is reported but does not stop the
      // retry: the larger margin may give a valid solid all the same.
      std::string problem = blockProblem;
      const TriMesh solid = roundedToFloat(
          problem.empty() ? carve(blocks[j], earlier, sweeps[attempt], diagonal, progress, &problem) : blocks[j]);
      piece.solidCheck = checkSolid(solid);
      piece.solid = solid;
      // The least margin of the earlier sweeps that reach the block (a
      // quarter of it where the margin folded a sweep): the gap the keys'
      // grooves allow for. The gap itself is measured on the final solids.
      piece.clearance = margins[attempt];
      carvedBy[j].clear();
      const auto box = boundingBox(blocks[j]);
      for (const int e : earlier) {
        const Sweep& sweep = sweeps[attempt][e];
        if (!sweep.problem.empty() || !boxesOverlap(box, sweep.box)) continue;
        piece.clearance = std::min(piece.clearance, sweep.grown);
        carvedBy[j].push_back({e, sweep.offsetProblem});
      }
      piece.carveProblem = problem;
      if (piece.solidCheck.ok() || !blockProblem.empty() || earlier.empty()) break;
    }
    if (!piece.solidCheck.ok() && blockProblem.empty() && !earlier.empty()) {
      // Every margin left an invalid solid (skull at the defaults: a piece
      // self-intersecting after all three). Carve once more at the largest
      // margin, leaving out each cut that breaks the solid: the piece is then
      // not clear of those pieces' paths, which the removability test and
      // the carve problem report, instead of a solid no slicer can use.
      std::string problem;
      const TriMesh solid =
          roundedToFloat(carve(blocks[j], earlier, sweeps.back(), diagonal, progress, &problem, /*checkEachCut=*/true));
      const SolidReport check = checkSolid(solid);
      if (check.ok()) {
        piece.solid = solid;
        piece.solidCheck = check;
        piece.carveProblem = problem;
      }
    }
    piece.cavityCoverage = cavityCoverage(parts[j], piece.solid, kCoverageTolerance * diagonal);
    progress.report("mold: pieces", 0.1 + 0.9 * (rank + 1) / count);
  }
  progress.checkCancel();

  r.removability = moldRemovability(pieceSolids(r.pieces), parts, directions, settings.removability, progress);
  if (settings.keys) addKeys(parts, directions, settings, diagonal, progress, r);
  dropCoveredVents(r);  // on the final solids: carving and keys may both reach over a vent
  measureGaps(parts, carvedBy, asked ? settings.clearance : 0.0, r);
  return r;
}

}  // namespace parting
