#include "core/mold_keys.h"

#include "core/mesh_boolean.h"
#include "core/mesh_io.h"
#include "core/solid_query.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

namespace parting {
namespace {

struct Candidate {
  int bump = -1, socket = -1;
  Vec3 at, normal;
  double room = 0.0;  ///< distance to the cast, capped: larger is better
};

/// Two unit vectors perpendicular to n and to each other.
std::pair<Vec3, Vec3> tangents(const Vec3& n) {
  const Vec3 a = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 t1 = n.cross(a).normalized();
  return {t1, n.cross(t1)};
}

/// The ball, pulled with its piece along `d` until it leaves `extent`, keeps
/// clear of the cast: samples half a radius apart, each 1.25 radii away (so
/// every point between them is a radius away). A path longer than 4096
/// samples (a radius far below the mold's size) counts as not clear.
bool pathClear(const Vec3& at, const Vec3& d, double radius, const SolidQuery& cast, const std::array<Vec3, 2>& extent) {
  for (int step = 0; step < 4096; ++step) {
    const Vec3 p = at + (0.5 * radius * step) * d;
    if ((p.array() < extent[0].array() - radius).any() || (p.array() > extent[1].array() + radius).any()) return true;
    if (cast.distance(p) < 1.25 * radius) return false;
  }
  return false;
}

/// Ball centres on the contact faces: points on every piece where an
/// earlier-carved piece lies within three clearances, the earlier piece
/// carrying the bump, keeping 1.5 radii from the cast.
std::vector<Candidate> contactCandidates(const std::vector<MoldPiece>& pieces,
                                         const std::vector<std::unique_ptr<SolidQuery>>& solids, const SolidQuery& cast,
                                         double radius, const KeyPlacement& placement, const Progress& progress) {
  std::vector<Candidate> out;
  for (int later = 0; later < static_cast<int>(pieces.size()); ++later) {
    progress.checkCancel();
    if (!solids[later]) continue;
    const double reach = 3.0 * pieces[later].clearance;
    std::vector<int> faceOf;
    const std::vector<Vec3> samples = sampleSurface(pieces[later].solid, placement.samplesPerPiece, &faceOf);
    for (size_t s = 0; s < samples.size(); ++s) {
      if (s % 256 == 0) progress.checkCancel();
      const Vec3& p = samples[s];
      int earlier = -1;
      double best = reach;
      for (int a = 0; a < static_cast<int>(pieces.size()); ++a) {
        if (a == later || !solids[a] || pieces[a].carveRank >= pieces[later].carveRank || !solids[a]->near(p, reach) ||
            std::count(placement.excludedPairs.begin(), placement.excludedPairs.end(), std::make_pair(a, later)))
          continue;
        const double d = solids[a]->distance(p);
        if (d <= best) best = d, earlier = a;
      }
      if (earlier < 0) continue;
      const Vec3 onEarlier = solids[earlier]->closestPoint(p);
      const Vec3 at = 0.5 * (p + onEarlier);
      const double room = cast.distance(at);
      if (room < 1.5 * radius) continue;
      // The later piece's outward normal points into the earlier piece.
      out.push_back({earlier, later, at, -faceNormal(pieces[later].solid, faceOf[s]), std::min(room, 4.0 * radius)});
    }
  }
  // Most room first; ties keep the sampling order (deterministic).
  std::stable_sort(out.begin(), out.end(), [](const Candidate& x, const Candidate& y) { return x.room > y.room; });
  return out;
}

/// The ball lies in the two pieces: its side towards the socket piece in it,
/// the other side in the bump piece, and around its rim on the contact face
/// both pieces face each other (probed a quarter radius off the face on each
/// side: the face itself lies in the clearance between them).
/// (`normal` points from the bump piece into the socket piece.)
bool ballFits(const Candidate& c, double radius, const std::vector<std::unique_ptr<SolidQuery>>& solids) {
  const SolidQuery& bump = *solids[c.bump];
  const SolidQuery& socket = *solids[c.socket];
  if (!socket.contains(c.at + radius * c.normal) || !bump.contains(c.at - radius * c.normal)) return false;
  const auto [t1, t2] = tangents(c.normal);
  const Vec3 off = 0.25 * radius * c.normal;
  for (const Vec3& t : {t1, Vec3(-t1), t2, Vec3(-t2)}) {
    const Vec3 q = c.at + radius * t;
    if (!bump.contains(q - off) || !socket.contains(q + off)) return false;
  }
  return true;
}

std::vector<MoldKey> placeKeys(const std::vector<Candidate>& candidates, double radius,
                               const std::vector<MoldPiece>& pieces,
                               const std::vector<std::unique_ptr<SolidQuery>>& solids, const SolidQuery& cast,
                               const std::array<Vec3, 2>& extent, const KeyPlacement& placement,
                               const Progress& progress) {
  std::vector<MoldKey> keys;
  std::map<std::pair<int, int>, int> perPair;
  for (const Candidate& c : candidates) {
    int& count = perPair[{c.bump, c.socket}];
    if (count >= placement.perPair) continue;
    const bool crowded = std::any_of(keys.begin(), keys.end(), [&](const MoldKey& k) {
      return (k.at - c.at).norm() < placement.spacing * radius;
    });
    progress.checkCancel();
    // The cheap tests first: the path test walks the ball out of the mold.
    if (crowded || !ballFits(c, radius, solids) || !pathClear(c.at, pieces[c.bump].frame.z, radius, cast, extent))
      continue;
    keys.push_back({c.bump, c.socket, c.at, c.normal, radius});
    ++count;
  }
  return keys;
}

/// The socket: what the ball sweeps through when the bump piece is pulled
/// along its direction, from the ball's bottom out past the socket piece,
/// one clearance wider than the ball (the prism's flat sides too).
TriMesh socketTool(const MoldKey& key, const MoldPiece& bump, const MoldPiece& socket) {
  constexpr int kSegments = 24;
  const double r = (key.radius + socket.clearance) / std::cos(3.141592653589793 / kSegments);
  const Vec3 c = bump.frame.toFrame(key.at);
  double top = c.z();
  for (const Vec3& v : socket.solid.V) top = std::max(top, bump.frame.toFrame(v).z());
  TriMesh tool = cylinder(c.x(), c.y(), r, c.z() - r, top + r, kSegments);
  for (Vec3& p : tool.V) p = bump.frame.toInput(p);
  return tool;
}

/// `op` applied to `solid`, cleaned and rounded as the carving does; nullopt
/// unless the result is a valid solid that still molds all it did.
template <class Op>
std::optional<TriMesh> checkedResult(const TriMesh& solid, const TriMesh& part, double coverageBefore, double tolerance,
                                     double shortEdge, const Op& op) {
  std::string why;
  const std::optional<TriMesh> result = op(solid, &why);
  if (!result) return std::nullopt;
  TriMesh rounded = roundedToFloat(collapseShortEdges(*result, shortEdge));
  if (!checkSolid(rounded).ok()) return std::nullopt;
  if (cavityCoverage(part, rounded, tolerance) < coverageBefore - 1e-9) return std::nullopt;
  return rounded;
}

}  // namespace

std::vector<MoldKey> addRegistrationKeys(std::vector<MoldPiece>& pieces, const std::vector<TriMesh>& parts,
                                        double radius, double coverageTolerance, int* leftOut,
                                        const KeyPlacement& placement, const Progress& progress) {
  *leftOut = 0;
  if (pieces.size() < 2 || !(radius > 0.0)) return {};
  progress.report("mold: keys", 0.0);
  std::vector<std::unique_ptr<SolidQuery>> solids(pieces.size());
  Vec3 lo = Vec3::Constant(1e300), hi = -lo;
  for (size_t i = 0; i < pieces.size(); ++i) {
    if (!pieces[i].solidCheck.ok()) continue;  // no key on a piece that is already wrong
    solids[i] = std::make_unique<SolidQuery>(pieces[i].solid);
    lo = lo.cwiseMin(solids[i]->box()[0]), hi = hi.cwiseMax(solids[i]->box()[1]);
  }
  const TriMesh castMesh = castSurface(parts);
  if (castMesh.F.empty()) return {};
  const SolidQuery cast(castMesh);
  const std::array<Vec3, 2> extent = {lo.cwiseMin(cast.box()[0]), hi.cwiseMax(cast.box()[1])};
  const std::vector<MoldKey> placed =
      placeKeys(contactCandidates(pieces, solids, cast, radius, placement, progress), radius, pieces, solids, cast,
                extent, placement, progress);

  const double shortEdge = 1e-6 * (hi - lo).norm();
  std::vector<MoldKey> made;
  for (size_t k = 0; k < placed.size(); ++k) {
    progress.checkCancel();
    const MoldKey& key = placed[k];
    MoldPiece& bump = pieces[key.bump];
    MoldPiece& socket = pieces[key.socket];
    const TriMesh ball = icosphere(key.at, key.radius, 2);
    const std::optional<TriMesh> withBump = checkedResult(
        bump.solid, parts[key.bump], bump.cavityCoverage, coverageTolerance, shortEdge,
        [&](const TriMesh& s, std::string* why) { return meshUnion(s, ball, why); });
    const std::optional<TriMesh> withSocket = withBump ? checkedResult(
        socket.solid, parts[key.socket], socket.cavityCoverage, coverageTolerance, shortEdge,
        [&](const TriMesh& s, std::string* why) { return meshDifference(s, socketTool(key, bump, socket), why); })
                                                       : std::nullopt;
    progress.report("mold: keys", double(k + 1) / placed.size());
    if (!withBump || !withSocket) {
      ++*leftOut;
      continue;
    }
    bump.solid = *withBump;
    bump.solidCheck = checkSolid(bump.solid);
    socket.solid = *withSocket;
    socket.solidCheck = checkSolid(socket.solid);
    made.push_back(key);
  }
  return made;
}

}  // namespace parting
