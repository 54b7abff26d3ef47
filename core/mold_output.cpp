#include "core/mold_output.h"

#include "core/mesh_io.h"

#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;
using nlohmann::json;

namespace parting {

namespace {

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json keysJson(const MoldResult& mold) {
  json made = json::array();
  for (const MoldKey& k : mold.keys)
    made.push_back({{"bump", k.bump}, {"socket", k.socket}, {"at", vec(k.at)}, {"normal", vec(k.normal)},
                    {"radius", k.radius}});
  json j = {{"enabled", mold.settings.keys}, {"radius", mold.settings.keyRadius}, {"made", made},
            {"left_out", mold.keysLeftOut}};
  if (!mold.keysProblem.empty()) j["problem"] = mold.keysProblem;
  return j;
}

json ventsJson(const MoldResult& mold) {
  json unvented = json::array();
  for (const UnventedPocket& u : mold.unvented) unvented.push_back({{"at", vec(u.at)}, {"why", u.why}});
  int made = 0;
  for (const MoldPiece& p : mold.pieces) made += static_cast<int>(p.vents.size());
  return {{"enabled", mold.settings.vents}, {"radius", mold.settings.ventRadius}, {"pocket_depth", mold.settings.ventDepth},
          {"made", made}, {"unvented", unvented}};
}

json pieceJson(int id, const MoldPiece& p) {
  json j = {{"solid", moldFileName(id, "stl")},
            {"solid_obj", moldFileName(id, "obj")},
            {"frame", frameToJson(p.frame)},
            {"back_height", p.backHeight},
            {"spout", p.spout},
            {"carve_rank", p.carveRank},
            {"clearance", p.clearance},
            {"gap", p.gap >= 0.0 ? json(p.gap) : json(nullptr)},
            {"cavity_coverage", p.cavityCoverage},
            {"solid_check", p.solidCheck.toJson()}};
  if (p.spout || !p.spoutProblem.empty()) j["spout_at"] = vec(p.spoutAt);
  j["vents"] = json::array();
  for (const Vec3& v : p.vents) j["vents"].push_back(vec(v));
  if (!p.spoutProblem.empty()) j["spout_problem"] = p.spoutProblem;
  if (!p.carveProblem.empty()) j["carve_problem"] = p.carveProblem;
  if (!p.clearanceProblem.empty()) j["clearance_problem"] = p.clearanceProblem;
  return j;
}

}  // namespace

std::string moldFileName(int id, const std::string& kind) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "mold_%02d.%s", id, kind.c_str());
  return buf;
}

std::vector<json> writeMoldFiles(const std::string& dirName, const MoldResult& mold, const std::string& units,
                                 json* summary) {
  const fs::path dir(dirName);
  std::vector<json> parts;
  for (int id = 0; id < static_cast<int>(mold.pieces.size()); ++id) {
    const MoldPiece& p = mold.pieces[id];
    writeStl((dir / moldFileName(id, "stl")).string(), p.solid);
    writeObj((dir / moldFileName(id, "obj")).string(), p.solid);
    parts.push_back(pieceJson(id, p));
  }
  const MoldSettings& s = mold.settings;
  *summary = {{"wall", s.wall},
              {"spout", s.spout},
              {"spout_radius", s.spoutRadius},
              {"pour_direction", vec(s.pourDirection)},
              {"clearance", s.clearance > 0.0 ? json(s.clearance) : json(nullptr)},
              {"units", units},
              {"coordinates", "mold_NN.stl/.obj are in input coordinates, assembled around the cast; each piece "
                              "comes off along its part's direction (frame z)"},
              {"keys", keysJson(mold)},
              {"vents", ventsJson(mold)},
              {"complete", mold.complete()},
              {"min_cavity_coverage", kMinCavityCoverage},
              {"removability", mold.removability.toJson()}};
  return parts;
}

}  // namespace parting
