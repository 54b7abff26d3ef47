#include "core/mold_check.h"

#include "core/mesh_io.h"
#include "core/mold.h"
#include "core/solid_check.h"
#include "core/solid_query.h"

#include <filesystem>
#include <memory>
#include <sstream>

namespace fs = std::filesystem;

namespace parting {

namespace {

CheckItem failed(const std::string& name, const std::string& detail) { return {name, false, detail, 1}; }

std::string joined(const std::vector<int>& ids) {
  std::ostringstream out;
  for (size_t i = 0; i < ids.size(); ++i) out << (i ? ", " : "") << ids[i];
  return out.str();
}

/// The pieces named in result.json's parts[i].mold.solid, in part order;
/// an empty string or why they could not be read.
std::string readPieces(const nlohmann::json& result, const std::string& dir, std::vector<TriMesh>* pieces) {
  const nlohmann::json& list = result["parts"];
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string file = list[i].value("mold", nlohmann::json::object()).value("solid", "");
    try {
      pieces->push_back(readTriangles((fs::path(dir) / file).string()));
    } catch (const std::exception& e) {
      return std::string("cannot read a mold piece: ") + e.what();
    }
  }
  return "";
}

}  // namespace

CheckItem checkMoldKeys(const nlohmann::json& result, const std::string& dir) {
  const nlohmann::json summary = result.value("mold", nlohmann::json());
  const nlohmann::json keys = summary.is_object() ? summary.value("keys", nlohmann::json()) : nlohmann::json();
  if (!keys.is_object() || !keys.contains("made") || !keys["made"].is_array())
    return failed("keys", "result.json: no \"mold.keys.made\" list");
  if (keys["made"].empty())
    return {"keys", true, keys.value("enabled", false) ? "no keys were made, as result.json says" : "keys are off"};
  std::vector<TriMesh> pieces;
  if (const std::string problem = readPieces(result, dir, &pieces); !problem.empty()) return failed("keys", problem);
  std::vector<std::unique_ptr<SolidQuery>> inside(pieces.size());
  int index = 0;
  for (const nlohmann::json& k : keys["made"]) {
    const int bump = k.value("bump", -1), socket = k.value("socket", -1);
    const double radius = k.value("radius", 0.0);
    if (bump < 0 || socket < 0 || bump >= int(pieces.size()) || socket >= int(pieces.size()) || bump == socket ||
        !(radius > 0.0) || !k.contains("at") || !k.contains("normal"))
      return failed("keys", "result.json: key " + std::to_string(index) + " is malformed");
    const Vec3 at(k["at"][0].get<double>(), k["at"][1].get<double>(), k["at"][2].get<double>());
    const Vec3 n = Vec3(k["normal"][0].get<double>(), k["normal"][1].get<double>(), k["normal"][2].get<double>()).normalized();
    for (const int i : {bump, socket})
      if (!inside[i]) inside[i] = std::make_unique<SolidQuery>(pieces[i]);
    // Halfway out on the socket's side: the bump piece's ball, the socket piece's groove.
    const Vec3 q = at + 0.5 * radius * n;
    if (!inside[bump]->contains(q) || inside[socket]->contains(q))
      return failed("keys", "key " + std::to_string(index) + ": mold_" + std::to_string(bump) +
                                " has no ball in mold_" + std::to_string(socket) + "'s groove at the point result.json gives");
    ++index;
  }
  return {"keys", true, std::to_string(index) + " keys: each ball is on its piece and in the other's groove"};
}

CheckItem checkMoldVents(const nlohmann::json& result, const std::string& dir) {
  const nlohmann::json summary = result.value("mold", nlohmann::json());
  const double wall = summary.is_object() ? summary.value("wall", 0.0) : 0.0;
  const nlohmann::json& list = result["parts"];
  int vents = 0;
  for (size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json mold = list[i].value("mold", nlohmann::json::object());
    const nlohmann::json holes = mold.value("vents", nlohmann::json::array());
    if (holes.empty()) continue;
    if (!(wall > 0.0) || !mold.contains("frame")) return failed("vents", "result.json: vents without a wall or frame");
    const nlohmann::json& z = mold["frame"]["z"];
    const Vec3 d = Vec3(z[0].get<double>(), z[1].get<double>(), z[2].get<double>()).normalized();
    TriMesh piece;
    try {
      piece = readTriangles((fs::path(dir) / mold.value("solid", "")).string());
    } catch (const std::exception& e) {
      return failed("vents", std::string("cannot read a mold piece: ") + e.what());
    }
    const SolidQuery query(piece);
    for (const nlohmann::json& v : holes) {
      // Half a wall above the pocket along the piece's direction: inside the hole, not in material.
      const Vec3 at(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
      if (query.contains(at + 0.5 * wall * d))
        return failed("vents", "mold_" + std::to_string(i) + " has material where result.json puts a vent, above (" +
                                   std::to_string(at.x()) + ", " + std::to_string(at.y()) + ", " + std::to_string(at.z()) + ")");
      ++vents;
    }
  }
  const size_t unvented = summary.is_object() ? summary.value("vents", nlohmann::json::object())
                                                    .value("unvented", nlohmann::json::array()).size()
                                              : 0;
  return {"vents", true, std::to_string(vents) + " vents open where result.json says" +
                             (unvented ? "; " + std::to_string(unvented) + " air pockets unvented, as it says" : "")};
}

CheckItem checkMoldPiece(const nlohmann::json& entry, const std::string& dir) {
  const nlohmann::json mold = entry.value("mold", nlohmann::json());
  if (!mold.is_object() || mold.value("solid", "").empty())
    return failed("solid", "result.json: part has no \"mold\" entry with a \"solid\" file");
  return checkSolidFile((fs::path(dir) / mold.value("solid", "")).string());
}

CheckItem checkMoldRemoval(const nlohmann::json& result, const std::vector<TriMesh>& parts,
                           const std::vector<Vec3>& directions, const std::string& dir, const Progress& progress) {
  const nlohmann::json summary = result.value("mold", nlohmann::json());
  const nlohmann::json claim = summary.is_object() ? summary.value("removability", nlohmann::json()) : nlohmann::json();
  if (!claim.is_object() || !claim.contains("removable") || !claim["removable"].is_boolean())
    return failed("removal", "result.json: no \"mold.removability.removable\" verdict");
  std::vector<TriMesh> pieces;
  if (const std::string problem = readPieces(result, dir, &pieces); !problem.empty()) return failed("removal", problem);
  if (pieces.size() != parts.size()) return failed("removal", "result.json: pieces and parts differ in number");
  // Each piece must still mold its part, as result.json's "complete" says.
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const TriMesh& p : pieces)
    for (const Vec3& v : p.V) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  std::vector<int> incomplete;
  for (size_t i = 0; i < pieces.size(); ++i)
    if (cavityCoverage(parts[i], pieces[i], kCoverageTolerance * (hi - lo).norm()) < kMinCavityCoverage)
      incomplete.push_back(static_cast<int>(i));
  const bool complete = incomplete.empty();
  if (summary.value("complete", !complete) != complete)
    return failed("removal", "result.json says the mold is " + std::string(complete ? "incomplete" : "complete") +
                                 ", but on the files " +
                                 (complete ? "every piece molds its part" : "pieces " + joined(incomplete) +
                                                                              " mold less than 99% of their part"));
  RemovabilityOptions options;
  options.samplesPerPiece = claim.value("samples_per_piece", options.samplesPerPiece);
  if (options.samplesPerPiece < 1 || options.samplesPerPiece > 10000000)
    return failed("removal", "result.json: samples_per_piece out of range");
  const RemovabilityResult found = moldRemovability(pieces, parts, directions, options, progress);
  const bool claimed = claim["removable"].get<bool>();
  std::string detail = found.removable ? "pieces come off in the order " + joined(found.order)
                                       : "pieces " + joined(found.stuck) + " cannot come off";
  if (!found.removable && !found.explain().empty()) detail += " (" + found.explain().front() + ")";
  if (claimed != found.removable)
    return failed("removal", "result.json says " + std::string(claimed ? "removable" : "not removable") +
                                 ", but on the files: " + detail);
  if (!complete) detail += "; pieces " + joined(incomplete) + " mold less than 99% of their part";
  return {"removal", true, detail + (claimed && complete ? "" : "; as result.json says")};
}

}  // namespace parting
