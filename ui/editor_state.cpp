#include "ui/editor_state.h"

#include "render/renderer.h"
#include "ui/pieces_display.h"

#include <algorithm>
#include <cmath>

namespace parting {

void FrameStats::add(float ms) {
  constexpr size_t kWindow = 600;  // ten seconds at 60 Hz
  if (milliseconds.size() < kWindow) {
    milliseconds.push_back(ms);
  } else {
    milliseconds[next] = ms;
  }
  next = (next + 1) % kWindow;
}

float FrameStats::percentile(double p) const {
  if (milliseconds.empty()) return 0.0f;
  std::vector<float> sorted = milliseconds;
  const size_t k = std::min(sorted.size() - 1, static_cast<size_t>(std::floor(p * (sorted.size() - 1) + 0.5)));
  std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
  return sorted[k];
}

float FrameStats::last() const {
  if (milliseconds.empty()) return 0.0f;
  return milliseconds[(next + milliseconds.size() - 1) % milliseconds.size()];
}

void logMessage(EditorState& state, LogEntry::Level level, const std::string& text, std::vector<int> faces) {
  state.log.push_back({level, text, std::move(faces)});
  if (state.log.size() > 500) state.log.erase(state.log.begin());
}

void setMesh(EditorState& state, std::shared_ptr<const PreparedMesh> mesh, const std::string& path) {
  state.mesh = std::move(mesh);
  state.meshPath = path;
  state.meshVersion = newVersion();
  state.constraints = {};
  state.constraints.resize(state.mesh->loaded.mesh.numFaces());
  state.constraintsVersion = newVersion();
  state.snapshot.reset();
  state.undo.clear();
  state.selectedPart = -1;
  state.framedFaces.clear();
  state.framedVersion = newVersion();
  const TriMesh& m = state.mesh->loaded.mesh;
  state.brush.radius = 0.03 * boundingBoxDiagonal(m);
  const auto box = boundingBox(m);
  state.camera.fit(box[0], box[1]);
  setStandardView(state.camera, "iso");
}

namespace {

std::vector<uint8_t>& maskOf(UserConstraints& c, MaskKind kind) {
  return kind == MaskKind::NoSeam ? c.noSeam : c.noDeform;
}

void applyStroke(EditorState& state, const StrokeEdit& stroke, bool forward) {
  std::vector<uint8_t>& mask = maskOf(state.constraints, stroke.mask);
  for (size_t i = 0; i < stroke.faces.size(); ++i) {
    const int f = stroke.faces[i];
    if (f >= 0 && f < static_cast<int>(mask.size())) mask[f] = forward ? stroke.after : stroke.before[i];
  }
  state.constraintsVersion = newVersion();
  state.requests.constraintsChanged = true;
}

}  // namespace

void undoEdit(EditorState& state) {
  if (!state.undo.canUndo()) return;
  const Edit& edit = state.undo.undo();
  if (const auto* stroke = std::get_if<StrokeEdit>(&edit)) {
    applyStroke(state, *stroke, false);
    logMessage(state, LogEntry::Level::Info, "undo stroke (" + std::to_string(stroke->faces.size()) + " faces)");
  } else if (const auto* options = std::get_if<OptionsEdit>(&edit)) {
    state.options = options->before;
    state.requests.optionsChanged = true;
    logMessage(state, LogEntry::Level::Info, "undo " + options->what);
  }
}

void redoEdit(EditorState& state) {
  if (!state.undo.canRedo()) return;
  const Edit& edit = state.undo.redo();
  if (const auto* stroke = std::get_if<StrokeEdit>(&edit)) {
    applyStroke(state, *stroke, true);
    logMessage(state, LogEntry::Level::Info, "redo stroke (" + std::to_string(stroke->faces.size()) + " faces)");
  } else if (const auto* options = std::get_if<OptionsEdit>(&edit)) {
    state.options = options->after;
    state.requests.optionsChanged = true;
    logMessage(state, LogEntry::Level::Info, "redo " + options->what);
  }
}

void commitOptionsChange(EditorState& state, const PipelineOptions& before, const std::string& what) {
  state.undo.push(OptionsEdit{before, state.options, what});
  state.requests.optionsChanged = true;
}

namespace {

/// The bounding box of the pieces as the renderer places them: each moved
/// out along its direction by the exploded view's offset.
std::array<Vec3, 2> explodedPiecesBox(const PiecesDisplay& pieces, float explode) {
  const double diagonal = boundingBoxDiagonal(pieces.mesh);
  Vec3 lo = Vec3::Constant(1e300), hi = -lo;
  for (size_t f = 0; f < pieces.mesh.F.size(); ++f) {
    const size_t piece = pieces.faceData[f] & kPartMask;
    const Vec3 offset = piece < pieces.parts.size() ? explodeOffset(pieces.parts[piece], explode, diagonal) : Vec3::Zero();
    for (const int v : pieces.mesh.F[f]) lo = lo.cwiseMin(pieces.mesh.V[v] + offset), hi = hi.cwiseMax(pieces.mesh.V[v] + offset);
  }
  return {lo, hi};
}

}  // namespace

void frameFaces(EditorState& state, const std::vector<int>& faces) {
  if (!state.mesh) return;
  const TriMesh& m = state.mesh->loaded.mesh;
  const Snapshot* snap = state.snapshot.get();
  if (faces.empty() && state.view.showPieces && snap && snap->pieces && !snap->pieces->mesh.F.empty()) {
    const auto box = explodedPiecesBox(*snap->pieces, state.view.explode);
    state.camera.fit(box[0], box[1]);
    return;
  }
  if (faces.empty()) {
    const auto box = boundingBox(m);
    state.camera.fit(box[0], box[1]);
    return;
  }
  Vec3 lo = Vec3::Constant(1e300), hi = -lo;
  for (int f : faces) {
    if (f < 0 || f >= m.numFaces()) continue;
    for (int v : m.F[f]) lo = lo.cwiseMin(m.V[v]), hi = hi.cwiseMax(m.V[v]);
  }
  if (lo.x() > hi.x()) return;
  const double sceneRadius = 0.5 * boundingBoxDiagonal(m);
  state.camera.fit(lo, hi);
  state.camera.distance = std::max(state.camera.distance, 0.05 * sceneRadius);
  state.camera.sceneRadius = sceneRadius + (state.camera.target - 0.5 * (boundingBox(m)[0] + boundingBox(m)[1])).norm();
}

namespace {

bool sameParts(const std::vector<ScenePart>& a, const std::vector<ScenePart>& b) {
  auto same = [](const ScenePart& p, const ScenePart& q) {
    return p.direction == q.direction && p.centroid == q.centroid && p.anchor == q.anchor && p.color == q.color;
  };
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), same);
}

}  // namespace

void SceneSync::update(const EditorState& state, Scene& scene) {
  const std::optional<BrushCursor> cursor = scene.view.brush;  // set by the app, kept
  scene.view = state.view;
  scene.view.brush = cursor;
  scene.view.selectedPart = state.selectedPart;
  scene.view.buildVolume = state.options.buildVolume;
  if (!state.mesh) {
    scene.original.mesh = nullptr;
    scene.deformed.mesh = nullptr;
    scene.pieces.mesh = nullptr;
    pieces_ = nullptr;
    return;
  }
  const PreparedMesh& mesh = *state.mesh;
  const Snapshot* snap = state.snapshot.get();
  const uint64_t generation = snap ? snap->generation : 0;
  const DisplayParts* parts = snap ? snap->parts.get() : nullptr;
  const bool meshChanged = mesh_ != &mesh || meshVersion_ != state.meshVersion;
  if (meshChanged) {
    scene.original.mesh = &mesh.loaded.mesh;
    scene.original.geometryVersion = state.meshVersion;
    scene.original.closed = isClosedOutward(mesh.loaded.mesh, mesh.topology);
  }
  const bool labelsChanged = meshChanged || generation != generation_ || parts != parts_;
  if (labelsChanged || constraintsVersion_ != state.constraintsVersion || framedVersion_ != state.framedVersion) {
    static const std::vector<int> none;
    const std::vector<int>& facePart = parts ? parts->facePart : none;
    std::vector<ScenePart> sceneParts =
        makeSceneParts(mesh.loaded.mesh, facePart, parts ? parts->directions : std::vector<Vec3>{});
    std::vector<uint32_t> faceData = packFaceData(mesh.topology, facePart, sceneParts, mesh.normals,
                                                  state.constraints.noSeam, state.constraints.noDeform,
                                                  minFacing(state.options));
    for (int f : state.framedFaces) {
      if (f >= 0 && f < static_cast<int>(faceData.size())) faceData[f] |= kFaceHighlight;
    }
    // The worker publishes snapshots that often show the same labeling (a
    // new energy or stage only); the same words keep the version, so the view
    // is not re-rendered (a 400k-face redraw costs ~100 ms on llvmpipe).
    if (meshChanged || faceData != scene.original.faceData || !sameParts(sceneParts, scene.parts)) {
      scene.parts = std::move(sceneParts);
      scene.original.faceData = std::move(faceData);
      scene.original.faceDataVersion = newVersion();
    }
  }
  const DeformedResult* deformed = snap ? snap->deformed.get() : nullptr;
  if (meshChanged || deformed != deformed_) {
    scene.original.vertexScalar.clear();
    scene.deformed.mesh = nullptr;
    if (deformed) {
      for (const Vec3& d : deformed->vertexDisplacement) scene.original.vertexScalar.push_back(float(d.norm()));
      scene.deformed.mesh = &deformed->deformed;
      scene.deformed.geometryVersion = newVersion();
      // The worker prepares the drawable form; computing it here is the fallback.
      const DeformedDisplay display = snap->deformedDisplay ? *snap->deformedDisplay : makeDeformedDisplay(*deformed, minFacing(state.options));
      scene.deformedParts = display.parts;
      scene.deformed.faceData = display.faceData;
      scene.deformed.faceDataVersion = newVersion();
    }
    scene.original.scalarVersion = newVersion();
  }
  const PiecesDisplay* pieces = snap ? snap->pieces.get() : nullptr;
  if (meshChanged || pieces != pieces_) {
    scene.pieces.mesh = pieces ? &pieces->mesh : nullptr;
    if (pieces) {
      scene.pieces.geometryVersion = newVersion();
      scene.pieces.faceData = pieces->faceData;
      scene.pieces.faceDataVersion = newVersion();
      scene.pieces.vertexScalar = pieces->vertexScalar;
      scene.pieces.scalarVersion = newVersion();
      scene.pieceParts = pieces->parts;
    }
  }
  pieces_ = pieces;
  mesh_ = &mesh;
  meshVersion_ = state.meshVersion;
  generation_ = generation;
  parts_ = parts;
  constraintsVersion_ = state.constraintsVersion;
  framedVersion_ = state.framedVersion;
  deformed_ = deformed;
}

}  // namespace parting
