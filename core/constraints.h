// User constraints painted in the editor or given with --constraints (Sec 5.3):
// per-face "no seam" and "no deformation" masks. The JSON format is shared by
// the CLI and the editor's session files:
//   { "format": "parting-constraints", "version": 1, "faces": 1234,
//     "no_seam": [3, 4, 5, ...], "no_deform": [10, 11, ...] }
// Face ids are input face order after fan triangulation of polygons.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace parting {

struct UserConstraints {
  std::vector<uint8_t> noSeam;    ///< per face: 1 = no edge of this face may be a seam
  std::vector<uint8_t> noDeform;  ///< per face: 1 = may only take labels whose direction it satisfies (C1) for

  bool empty() const;
  /// Resizes both masks to `faces` entries, zero-filled where new.
  void resize(int faces);
};

/// Parses the constraint JSON; `faces` is the mesh's face count. Throws InputError
/// naming `source` on malformed content, a face count mismatch or an id out of range.
UserConstraints constraintsFromJson(const nlohmann::json& j, int faces, const std::string& source);
nlohmann::json constraintsToJson(const UserConstraints& c);
/// Reads a constraint file (InputError on any problem, naming the file).
UserConstraints loadConstraints(const std::string& path, int faces);
/// Writes a constraint file atomically (temporary name, then rename).
void saveConstraints(const std::string& path, const UserConstraints& c);

}  // namespace parting
