#include "app/session_io.h"

#include "core/default_model.h"
#include "core/errors.h"
#include "core/mesh_io.h"

#include <filesystem>
#include <map>

namespace parting {
namespace {

LoadedMesh defaultModel() {
  LoadedMesh loaded;
  loaded.mesh = makeDefaultModel();
  loaded.path = "";
  loaded.inputTriangles = loaded.mesh.numFaces();
  loaded.inputToFace.resize(loaded.mesh.F.size());
  for (size_t f = 0; f < loaded.mesh.F.size(); ++f) loaded.inputToFace[f] = static_cast<int>(f);
  loaded.flipped.assign(loaded.mesh.F.size(), 0);
  loaded.components = 1;
  return loaded;
}

/// Session labels -> a snapshot the viewer shows before the worker has sets.
std::shared_ptr<const Snapshot> restoredSnapshot(const PreparedMesh& mesh, const Session& session) {
  auto snap = std::make_shared<Snapshot>();
  snap->stage = "restored";
  snap->progress = 1.0;  // the labeling is complete, only the sets are not computed yet
  snap->labels = session.labels;
  snap->labelDirections = std::make_shared<const std::vector<Vec3>>(session.labelDirections);
  snap->parts = std::make_shared<const DisplayParts>(computeDisplayParts(
      mesh.loaded.mesh, mesh.topology, mesh.normals, snap->labels, *snap->labelDirections));
  return snap;
}

}  // namespace

std::shared_ptr<const PreparedMesh> loadPreparedMesh(const std::string& path) {
  LoadedMesh loaded = (path.empty() || path == "<default>") ? defaultModel() : loadMesh(path);
  return std::make_shared<const PreparedMesh>(prepareMesh(std::move(loaded)));
}

void openDocument(EditorState& state, const std::string& path) {
  if (path.empty() || path == "<default>" || !isSessionFile(path)) {
    auto mesh = loadPreparedMesh(path);
    setMesh(state, std::move(mesh), path == "<default>" ? "" : path);
    state.meshPathInput = state.meshPath;
    logMessage(state, LogEntry::Level::Info, "opened " + (state.meshPath.empty() ? "the built-in model" : path));
    return;
  }
  const Session session = loadSession(path);
  const std::string meshPath = resolveMeshPath(path, session.meshPath);
  auto mesh = loadPreparedMesh(meshPath);
  if (mesh->loaded.mesh.numFaces() != session.faces) {
    throw InputError(path, "session is for " + std::to_string(session.faces) + " faces, " +
                               (meshPath.empty() ? "the built-in model" : meshPath) + " has " +
                               std::to_string(mesh->loaded.mesh.numFaces()));
  }
  setMesh(state, mesh, meshPath);
  state.options = session.options;
  if (!session.constraints.noSeam.empty() || !session.constraints.noDeform.empty()) {
    state.constraints = session.constraints;
    state.constraints.resize(session.faces);
  }
  state.constraintsVersion = newVersion();
  if (!session.labels.empty()) state.snapshot = restoredSnapshot(*mesh, session);
  viewFromJson(session.view, state);
  state.sessionPath = path;
  state.sessionPathInput = path;
  state.meshPathInput = meshPath;
  logMessage(state, LogEntry::Level::Info, "opened session " + path);
}

Session sessionFromState(const EditorState& state, const std::string& sessionPath) {
  Session s;
  s.meshPath = state.meshPath;
  if (!s.meshPath.empty() && !sessionPath.empty()) {
    namespace fs = std::filesystem;
    const fs::path base = fs::absolute(fs::path(sessionPath)).parent_path();
    s.meshPath = fs::absolute(state.meshPath).lexically_relative(base).string();
  }
  s.faces = state.mesh ? state.mesh->loaded.mesh.numFaces() : 0;
  s.options = state.options;
  s.constraints = state.constraints;
  if (const Snapshot* snap = state.snapshot.get(); snap && !snap->labels.empty() && snap->labelDirections) {
    // Store only the labels in use, renumbered in order of first appearance.
    std::map<int, int> compact;
    s.labels.reserve(snap->labels.size());
    for (int l : snap->labels) {
      auto [it, inserted] = compact.emplace(l, static_cast<int>(compact.size()));
      if (inserted) s.labelDirections.push_back((*snap->labelDirections)[l]);
      s.labels.push_back(it->second);
    }
  }
  s.view = viewToJson(state);
  return s;
}

nlohmann::json viewToJson(const EditorState& state) {
  const ViewSettings& v = state.view;
  return {{"camera", cameraToJson(state.camera)},
          {"flat_shading", v.flatShading},
          {"wireframe", v.wireframe},
          {"seams", v.seams},
          {"arrows", v.arrows},
          {"overlays", v.overlays},
          {"violations", v.violations},
          {"heat_map", v.heatMap},
          {"heat_max", v.heatMax},
          {"show_deformed", v.showDeformed},
          {"explode", v.explode},
          {"selected_part", state.selectedPart},
          {"brush_radius", state.brush.radius},
          {"brush_mode", static_cast<int>(state.brush.mode)},
          {"show_panel", state.showPanel}};
}

void viewFromJson(const nlohmann::json& j, EditorState& state) {
  if (!j.is_object()) return;
  ViewSettings& v = state.view;
  if (j.contains("camera")) cameraFromJson(j["camera"], state.camera);
  v.flatShading = j.value("flat_shading", v.flatShading);
  v.wireframe = j.value("wireframe", v.wireframe);
  v.seams = j.value("seams", v.seams);
  v.arrows = j.value("arrows", v.arrows);
  v.overlays = j.value("overlays", v.overlays);
  v.violations = j.value("violations", v.violations);
  v.heatMap = j.value("heat_map", v.heatMap);
  v.heatMax = j.value("heat_max", v.heatMax);
  v.showDeformed = j.value("show_deformed", v.showDeformed);
  v.explode = j.value("explode", v.explode);
  state.selectedPart = j.value("selected_part", state.selectedPart);
  state.brush.radius = j.value("brush_radius", state.brush.radius);
  state.brush.mode = static_cast<BrushMode>(std::clamp(j.value("brush_mode", 0), 0, 2));
  state.showPanel = j.value("show_panel", state.showPanel);
}

}  // namespace parting
