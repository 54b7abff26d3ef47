// Editor sessions (Sec 5.3: the user paints constraints and re-runs the
// optimization; a session keeps that work). JSON:
//   { "format": "parting-session", "version": 1,
//     "mesh": "path/to/mesh.ply"  (relative paths are relative to the session file; "" = built-in model),
//     "faces": 1234,
//     "options": { "gamma": 0.05, "lambda": 1000, ... },        (PipelineOptions, every field)
//     "constraints": { "format": "parting-constraints", ... },   (core/constraints.h format, embedded)
//     "labels": [0, 0, 3, ...],            (per face: index into label_directions; [] = no labeling)
//     "label_directions": [[x, y, z], ...], (unit fabrication direction of each label, unit-cube frame)
//     "view": { ... } }                    (camera and view settings, written and read by the app)
// Labels are stored with their directions rather than as candidate-set
// indices, so reopening shows the parts at once, before the sets are recomputed.
#pragma once

#include "core/constraints.h"
#include "core/mesh.h"
#include "core/pipeline.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace parting {

struct Session {
  std::string meshPath;                 ///< as stored (relative to the session file, or absolute); "" = built-in model
  int faces = 0;                        ///< face count of the mesh the masks and labels refer to
  PipelineOptions options;
  UserConstraints constraints;          ///< masks sized `faces` (or empty)
  std::vector<int> labels;              ///< per face, index into labelDirections; empty = none
  std::vector<Vec3> labelDirections;    ///< unit directions (unit-cube frame; the same in input coordinates)
  nlohmann::json view = nlohmann::json::object();  ///< opaque to core: camera and view settings
};

nlohmann::json optionsToJson(const PipelineOptions& options);
/// Reads what optionsToJson wrote; absent fields keep their defaults. Throws
/// InputError naming `source` for a field of the wrong type or out of range.
PipelineOptions optionsFromJson(const nlohmann::json& j, const std::string& source);

nlohmann::json sessionToJson(const Session& session);
/// Throws InputError naming `source` on a wrong format tag, wrong types,
/// labels out of range or a label/mask count that differs from "faces".
Session sessionFromJson(const nlohmann::json& j, const std::string& source);

/// Reads a session file (InputError naming the file on any problem).
Session loadSession(const std::string& path);
/// Writes a session file atomically (temporary name, then rename).
void saveSession(const std::string& path, const Session& session);
/// The mesh path of a session resolved against the session file's directory.
std::string resolveMeshPath(const std::string& sessionPath, const std::string& meshPath);
/// True when the file looks like a session (".json" extension or a parting-session tag).
bool isSessionFile(const std::string& path);

}  // namespace parting
