#include "core/constraints.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/errors.h"
#include "core/mesh_io.h"

namespace parting {

namespace {

const char* const kFormat = "parting-constraints";
constexpr int kVersion = 1;

// Reads one face-id list into `mask`; a missing key is an empty list.
void readFaceList(const nlohmann::json& j, const char* key, int faces, const std::string& source,
                  std::vector<uint8_t>& mask) {
  mask.assign(static_cast<size_t>(faces), 0);
  const auto it = j.find(key);
  if (it == j.end()) return;
  if (!it->is_array()) throw InputError(source, std::string("\"") + key + "\" must be an array of face ids");
  for (size_t i = 0; i < it->size(); ++i) {
    const nlohmann::json& id = (*it)[i];
    // Integral JSON numbers only: 3.0 or "3" are rejected rather than silently rounded.
    if (!id.is_number_integer())
      throw InputError(
          source, std::string("\"") + key + "\"[" + std::to_string(i) + "] is not an integer face id: " + id.dump());
    const int64_t f = id.is_number_unsigned() ? static_cast<int64_t>(std::min<uint64_t>(id.get<uint64_t>(), INT64_MAX))
                                              : id.get<int64_t>();
    if (f < 0 || f >= faces)
      throw InputError(source, std::string("\"") + key + "\"[" + std::to_string(i) + "] = " + std::to_string(f) +
                                   " is out of range (the mesh has " + std::to_string(faces) + " faces)");
    mask[static_cast<size_t>(f)] = 1;
  }
}

void checkHeader(const nlohmann::json& j, int faces, const std::string& source) {
  if (!j.is_object()) throw InputError(source, "constraints must be a JSON object");
  const auto format = j.find("format");
  if (format == j.end() || !format->is_string() || format->get<std::string>() != kFormat)
    throw InputError(source, std::string("not a constraint file (\"format\" must be \"") + kFormat + "\")");
  const auto version = j.find("version");
  if (version != j.end() && (!version->is_number_integer() || version->get<int64_t>() != kVersion))
    throw InputError(source, "unsupported constraint file version " + version->dump() + " (expected 1)");
  const auto count = j.find("faces");
  if (count == j.end() || !count->is_number_integer())
    throw InputError(source, "\"faces\" (the mesh's face count) is missing or not an integer");
  if (count->get<int64_t>() != faces)
    throw InputError(source,
                     "written for a mesh with " + count->dump() + " faces, but this mesh has " + std::to_string(faces));
}

nlohmann::json faceList(const std::vector<uint8_t>& mask) {
  nlohmann::json ids = nlohmann::json::array();
  for (size_t f = 0; f < mask.size(); ++f)
    if (mask[f]) ids.push_back(static_cast<int64_t>(f));
  return ids;
}

}  // namespace

bool UserConstraints::empty() const {
  const auto none = [](const std::vector<uint8_t>& m) {
    return std::none_of(m.begin(), m.end(), [](uint8_t x) { return x != 0; });
  };
  return none(noSeam) && none(noDeform);
}

void UserConstraints::resize(int faces) {
  noSeam.resize(static_cast<size_t>(std::max(faces, 0)), 0);
  noDeform.resize(static_cast<size_t>(std::max(faces, 0)), 0);
}

UserConstraints constraintsFromJson(const nlohmann::json& j, int faces, const std::string& source) {
  checkHeader(j, faces, source);
  UserConstraints c;
  readFaceList(j, "no_seam", faces, source, c.noSeam);
  readFaceList(j, "no_deform", faces, source, c.noDeform);
  return c;
}

nlohmann::json constraintsToJson(const UserConstraints& c) {
  // The face count is that of the masks; both are kept at the mesh's size by `resize`.
  const size_t faces = std::max(c.noSeam.size(), c.noDeform.size());
  return {{"format", kFormat},
          {"version", kVersion},
          {"faces", faces},
          {"no_seam", faceList(c.noSeam)},
          {"no_deform", faceList(c.noDeform)}};
}

UserConstraints loadConstraints(const std::string& path, int faces) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "constraint file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open constraint file");
  std::ostringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    // e.what() quotes the offending bytes, which may be binary garbage: name the position only.
    throw InputError(path, "malformed JSON (syntax error at byte " + std::to_string(e.byte) + ")");
  }
  return constraintsFromJson(j, faces, path);
}

void saveConstraints(const std::string& path, const UserConstraints& c) {
  writeTextFile(path, constraintsToJson(c).dump() + "\n");
}

}  // namespace parting
