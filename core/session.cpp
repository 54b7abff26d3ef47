#include "core/session.h"

#include "core/errors.h"
#include "core/mesh_io.h"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace parting {
namespace {

constexpr const char* kFormat = "parting-session";
constexpr int kVersion = 1;

template <typename T>
void readField(const nlohmann::json& j, const char* key, T* value, const std::string& source) {
  if (!j.contains(key)) return;
  try {
    *value = j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(source, std::string("session field \"") + key + "\" has the wrong type");
  }
}

Vec3 readVec3(const nlohmann::json& j, const std::string& source, const char* what) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number()) {
    throw InputError(source, std::string(what) + " must be an array of three numbers");
  }
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

nlohmann::json optionalLength(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

void readOptionalLength(const nlohmann::json& j, const char* key, std::optional<double>* value,
                        const std::string& source) {
  if (!j.contains(key) || j[key].is_null()) return;
  double v = 0.0;
  readField(j, key, &v, source);
  *value = v;
}

// The mill parameters (core/mill.h); null = the default rule.
nlohmann::json millToJson(const MillOptions& m) {
  return {{"tool_radius", optionalLength(m.toolRadius)}, {"stepover", optionalLength(m.stepover)},
          {"feed", m.feed},  {"base_thickness", optionalLength(m.baseThickness)},
          {"pixel_size", optionalLength(m.pixelSize)}, {"max_pixels", m.maxPixels},
          {"tolerance", optionalLength(m.tolerance)}};
}

MillOptions millFromJson(const nlohmann::json& j, const std::string& source) {
  MillOptions m;
  if (!j.is_object()) throw InputError(source, "session \"options.mill\" must be an object");
  readOptionalLength(j, "tool_radius", &m.toolRadius, source);
  readOptionalLength(j, "stepover", &m.stepover, source);
  readField(j, "feed", &m.feed, source);
  readOptionalLength(j, "base_thickness", &m.baseThickness, source);
  readOptionalLength(j, "pixel_size", &m.pixelSize, source);
  readField(j, "max_pixels", &m.maxPixels, source);
  readOptionalLength(j, "tolerance", &m.tolerance, source);
  return m;
}

// The mold parameters (core/mold.h); null = the default rule.
nlohmann::json moldToJson(const MoldOptions& m) {
  const Vec3& p = m.pourDirection;
  return {{"wall", optionalLength(m.wall)}, {"spout", m.spout}, {"spout_radius", optionalLength(m.spoutRadius)},
          {"keys", m.keys}, {"key_radius", optionalLength(m.keyRadius)},
          {"vents", m.vents}, {"vent_radius", optionalLength(m.ventRadius)},
          {"clearance", optionalLength(m.clearance)},
          {"pour_direction", {p.x(), p.y(), p.z()}}, {"removal_samples", m.removability.samplesPerPiece}};
}

MoldOptions moldFromJson(const nlohmann::json& j, const std::string& source) {
  MoldOptions m;
  if (!j.is_object()) throw InputError(source, "session \"options.mold\" must be an object");
  readOptionalLength(j, "wall", &m.wall, source);
  readField(j, "spout", &m.spout, source);
  readOptionalLength(j, "spout_radius", &m.spoutRadius, source);
  readField(j, "keys", &m.keys, source);
  readOptionalLength(j, "key_radius", &m.keyRadius, source);
  readField(j, "vents", &m.vents, source);
  readOptionalLength(j, "vent_radius", &m.ventRadius, source);
  readOptionalLength(j, "clearance", &m.clearance, source);
  if (j.contains("pour_direction")) m.pourDirection = readVec3(j["pour_direction"], source, "options.mold.pour_direction");
  readField(j, "removal_samples", &m.removability.samplesPerPiece, source);
  return m;
}

// The print parameters (core/print.h); null = the default rule.
nlohmann::json printToJson(const PrintOptions& p) {
  return {{"overhang_angle", p.overhangAngle}, {"base_tolerance", optionalLength(p.baseTolerance)}};
}

PrintOptions printFromJson(const nlohmann::json& j, const std::string& source) {
  PrintOptions p;
  if (!j.is_object()) throw InputError(source, "session \"options.print\" must be an object");
  readField(j, "overhang_angle", &p.overhangAngle, source);
  readOptionalLength(j, "base_tolerance", &p.baseTolerance, source);
  return p;
}

}  // namespace

nlohmann::json optionsToJson(const PipelineOptions& o) {
  nlohmann::json j = {{"gamma", o.gamma},
                      {"lambda", o.lambda},
                      {"directions", o.directions},
                      {"refine_directions", o.refineDirections},
                      {"restarts", o.restarts},
                      {"seed", o.seed},
                      {"threads", o.threads},
                      {"shell", o.shell},
                      {"arap_iterations", o.arapIterations},
                      {"deform", o.deform},
                      {"max_part_deviation", o.maxPartDeviation},
                      {"repair_rounds", o.repairRounds},
                      {"small_part_share", o.smallPartShare}};
  if (o.buildVolume) j["build_volume"] = {o.buildVolume->x(), o.buildVolume->y(), o.buildVolume->z()};
  else j["build_volume"] = nullptr;
  j["process"] = processName(o.process);
  j["units"] = unitName(o.units);
  j["mill"] = millToJson(o.mill);
  j["mold"] = moldToJson(o.mold);
  j["print"] = printToJson(o.print);
  j["require_removable"] = o.requireRemovable;
  return j;
}

PipelineOptions optionsFromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw InputError(source, "session \"options\" must be an object");
  PipelineOptions o;
  readField(j, "gamma", &o.gamma, source);
  readField(j, "lambda", &o.lambda, source);
  readField(j, "directions", &o.directions, source);
  readField(j, "refine_directions", &o.refineDirections, source);
  readField(j, "restarts", &o.restarts, source);
  readField(j, "seed", &o.seed, source);
  readField(j, "threads", &o.threads, source);
  readField(j, "shell", &o.shell, source);
  readField(j, "arap_iterations", &o.arapIterations, source);
  readField(j, "deform", &o.deform, source);
  readField(j, "max_part_deviation", &o.maxPartDeviation, source);
  readField(j, "repair_rounds", &o.repairRounds, source);
  readField(j, "small_part_share", &o.smallPartShare, source);
  if (j.contains("build_volume") && !j["build_volume"].is_null()) {
    o.buildVolume = readVec3(j["build_volume"], source, "options.build_volume");
  }
  if (j.contains("process")) {
    std::string name;
    readField(j, "process", &name, source);
    const std::optional<Process> p = parseProcess(name);
    if (!p) throw InputError(source, "session options: unknown process \"" + name + "\"");
    o.process = *p;
  }
  if (j.contains("units")) {
    std::string name;
    readField(j, "units", &name, source);
    const std::optional<LengthUnit> u = parseUnit(name);
    if (!u) throw InputError(source, "session options: unknown units \"" + name + "\"");
    o.units = *u;
  }
  if (j.contains("mill") && !j["mill"].is_null()) o.mill = millFromJson(j["mill"], source);
  if (j.contains("mold") && !j["mold"].is_null()) o.mold = moldFromJson(j["mold"], source);
  if (j.contains("print") && !j["print"].is_null()) o.print = printFromJson(j["print"], source);
  readField(j, "require_removable", &o.requireRemovable, source);
  try {
    validatePipelineOptions(o);
  } catch (const InputError& e) {
    throw InputError(source, std::string("session options: ") + e.what());
  }
  return o;
}

nlohmann::json sessionToJson(const Session& s) {
  nlohmann::json directions = nlohmann::json::array();
  for (const Vec3& d : s.labelDirections) directions.push_back({d.x(), d.y(), d.z()});
  nlohmann::json constraints = nullptr;
  if (!s.constraints.noSeam.empty() || !s.constraints.noDeform.empty()) constraints = constraintsToJson(s.constraints);
  return {{"format", kFormat},      {"version", kVersion},           {"mesh", s.meshPath},
          {"faces", s.faces},       {"options", optionsToJson(s.options)}, {"constraints", constraints},
          {"labels", s.labels},     {"label_directions", directions}, {"view", s.view}};
}

Session sessionFromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object() || j.value("format", std::string()) != kFormat) {
    throw InputError(source, "not a parting session (missing \"format\": \"parting-session\")");
  }
  if (j.value("version", 0) != kVersion) throw InputError(source, "unsupported session version");
  Session s;
  readField(j, "mesh", &s.meshPath, source);
  readField(j, "faces", &s.faces, source);
  if (j.contains("options")) s.options = optionsFromJson(j["options"], source);
  if (j.contains("constraints") && !j["constraints"].is_null()) {
    s.constraints = constraintsFromJson(j["constraints"], s.faces, source);
  }
  readField(j, "labels", &s.labels, source);
  if (j.contains("label_directions")) {
    for (const auto& d : j["label_directions"]) s.labelDirections.push_back(readVec3(d, source, "label direction"));
  }
  if (!s.labels.empty() && static_cast<int>(s.labels.size()) != s.faces) {
    throw InputError(source, "session has " + std::to_string(s.labels.size()) + " labels for " +
                                 std::to_string(s.faces) + " faces");
  }
  for (size_t f = 0; f < s.labels.size(); ++f) {
    if (s.labels[f] < 0 || s.labels[f] >= static_cast<int>(s.labelDirections.size())) {
      throw InputError(source, "session label of face " + std::to_string(f) + " is out of range");
    }
  }
  if (j.contains("view") && j["view"].is_object()) s.view = j["view"];
  return s;
}

Session loadSession(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open session file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("malformed JSON: ") + e.what());
  }
  return sessionFromJson(j, path);
}

void saveSession(const std::string& path, const Session& session) {
  writeTextFile(path, sessionToJson(session).dump(1) + "\n");
}

std::string resolveMeshPath(const std::string& sessionPath, const std::string& meshPath) {
  if (meshPath.empty()) return meshPath;
  const std::filesystem::path p(meshPath);
  if (p.is_absolute()) return meshPath;
  return (std::filesystem::path(sessionPath).parent_path() / p).lexically_normal().string();
}

bool isSessionFile(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".json") return true;
  std::ifstream in(path);
  char head[256] = {};
  in.read(head, sizeof head - 1);
  return std::string(head).find(kFormat) != std::string::npos;
}

}  // namespace parting
