#include "core/mold_check.h"

#include "core/mesh_io.h"
#include "core/mold.h"
#include "core/solid_check.h"
#include "core/solid_query.h"

#include <filesystem>
#include <memory>
#include <optional>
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

/// Three numbers, or nullopt.
std::optional<Vec3> vec3(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 3) return std::nullopt;
  for (const nlohmann::json& x : j)
    if (!x.is_number()) return std::nullopt;
  return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

/// `item` run on result.json; a field of the wrong type fails the item instead of the whole check.
template <class Item>
CheckItem guarded(const char* name, const Item& item) {
  try {
    return item();
  } catch (const nlohmann::json::exception& e) {
    return failed(name, std::string("result.json: malformed (") + e.what() + ")");
  }
}

}  // namespace

std::string readMoldPieces(const nlohmann::json& result, const std::string& dir, std::vector<TriMesh>* pieces) {
  try {
    const nlohmann::json& list = result.at("parts");
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string file = list.at(i).at("mold").at("solid").get<std::string>();
      pieces->push_back(readTriangles((fs::path(dir) / file).string()));
    }
  } catch (const nlohmann::json::exception& e) {
    return std::string("result.json: a part has no \"mold\" solid (") + e.what() + ")";
  } catch (const std::exception& e) {
    return std::string("cannot read a mold piece: ") + e.what();
  }
  return "";
}

CheckItem checkMoldKeys(const nlohmann::json& result, const std::vector<TriMesh>& pieces) {
  return guarded("keys", [&]() -> CheckItem {
    const nlohmann::json summary = result.value("mold", nlohmann::json::object());
    if (!summary.is_object() || !summary.contains("keys"))
      return {"keys", true, "result.json lists no keys (written before keys existed)", 0, true};
    const nlohmann::json& keys = summary["keys"];
    if (!keys.is_object() || !keys.contains("made") || !keys["made"].is_array())
      return failed("keys", "result.json: no \"mold.keys.made\" list");
    if (keys["made"].empty())
      return {"keys", true, keys.value("enabled", false) ? "no keys were made, as result.json says" : "keys are off"};
    std::vector<std::unique_ptr<SolidQuery>> inside(pieces.size());
    int index = 0;
    for (const nlohmann::json& k : keys["made"]) {
      const int bump = k.value("bump", -1), socket = k.value("socket", -1);
      const double radius = k.value("radius", 0.0);
      const std::optional<Vec3> at = vec3(k.value("at", nlohmann::json())), normal = vec3(k.value("normal", nlohmann::json()));
      if (bump < 0 || socket < 0 || bump >= int(pieces.size()) || socket >= int(pieces.size()) || bump == socket ||
          !(radius > 0.0) || !at || !normal || !(normal->norm() > 0.0))
        return failed("keys", "result.json: key " + std::to_string(index) + " is malformed");
      for (const int i : {bump, socket})
        if (!inside[i]) inside[i] = std::make_unique<SolidQuery>(pieces[i]);
      // Halfway out on the socket's side: the bump piece's ball, the socket piece's groove.
      const Vec3 q = *at + 0.5 * radius * normal->normalized();
      if (!inside[bump]->contains(q) || inside[socket]->contains(q))
        return failed("keys", "key " + std::to_string(index) + ": mold_" + std::to_string(bump) + " has no ball in mold_" +
                                  std::to_string(socket) + "'s groove at the point result.json gives");
      ++index;
    }
    return {"keys", true, std::to_string(index) + " keys: each ball is on its piece and in the other's groove"};
  });
}

CheckItem checkMoldVents(const nlohmann::json& result, const std::vector<TriMesh>& pieces) {
  return guarded("vents", [&]() -> CheckItem {
    const nlohmann::json summary = result.value("mold", nlohmann::json::object());
    const double wall = summary.is_object() ? summary.value("wall", 0.0) : 0.0;
    // A piece's point-query tree is built only when a vent's probe falls in its bounding box.
    std::vector<std::array<Vec3, 2>> boxes;
    for (const TriMesh& p : pieces) boxes.push_back(boundingBox(p));
    std::vector<std::unique_ptr<SolidQuery>> queries(pieces.size());
    const auto inside = [&](size_t i, const Vec3& p) {
      if ((p.array() < boxes[i][0].array()).any() || (p.array() > boxes[i][1].array()).any()) return false;
      if (!queries[i]) queries[i] = std::make_unique<SolidQuery>(pieces[i]);
      return queries[i]->contains(p);
    };
    const nlohmann::json& list = result.at("parts");
    int vents = 0;
    for (size_t i = 0; i < list.size() && i < pieces.size(); ++i) {
      const nlohmann::json& mold = list.at(i).at("mold");
      const nlohmann::json holes = mold.value("vents", nlohmann::json::array());
      if (!holes.is_array() || holes.empty()) continue;
      const std::optional<Vec3> z = vec3(mold.value("frame", nlohmann::json::object()).value("z", nlohmann::json()));
      if (!(wall > 0.0) || !z || !(z->norm() > 0.0)) return failed("vents", "result.json: vents without a wall or frame");
      for (const nlohmann::json& v : holes) {
        const std::optional<Vec3> at = vec3(v);
        if (!at) return failed("vents", "result.json: a vent of mold_" + std::to_string(i) + " is malformed");
        // Half a wall above the pocket along the piece's direction: open in every piece, not material.
        const Vec3 q = *at + 0.5 * wall * z->normalized();
        for (size_t j = 0; j < pieces.size(); ++j)
          if (inside(j, q))
            return failed("vents", "mold_" + std::to_string(j) + " has material in mold_" + std::to_string(i) +
                                       "'s vent above (" + std::to_string(at->x()) + ", " + std::to_string(at->y()) +
                                       ", " + std::to_string(at->z()) + ")");
        ++vents;
      }
    }
    const size_t unvented = summary.is_object() ? summary.value("vents", nlohmann::json::object())
                                                      .value("unvented", nlohmann::json::array()).size()
                                                : 0;
    return {"vents", true, std::to_string(vents) + " vents open where result.json says" +
                               (unvented ? "; " + std::to_string(unvented) + " air pockets unvented, as it says" : "")};
  });
}

CheckItem checkMoldPiece(const nlohmann::json& entry, const std::string& dir) {
  const nlohmann::json mold = entry.value("mold", nlohmann::json());
  if (!mold.is_object() || mold.value("solid", "").empty())
    return failed("solid", "result.json: part has no \"mold\" entry with a \"solid\" file");
  return checkSolidFile((fs::path(dir) / mold.value("solid", "")).string());
}

CheckItem checkMoldRemoval(const nlohmann::json& result, const std::vector<TriMesh>& parts,
                           const std::vector<TriMesh>& pieces, const std::vector<Vec3>& directions,
                           const Progress& progress) {
  const nlohmann::json summary = result.value("mold", nlohmann::json());
  const nlohmann::json claim = summary.is_object() ? summary.value("removability", nlohmann::json()) : nlohmann::json();
  if (!claim.is_object() || !claim.contains("removable") || !claim["removable"].is_boolean())
    return failed("removal", "result.json: no \"mold.removability.removable\" verdict");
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
