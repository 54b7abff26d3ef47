#include "ui/brush_tool.h"

namespace parting {

void BrushTool::attach(const EditorState& state) {
  mesh_ = state.mesh;
  stroking_ = false;
  if (!mesh_) {
    bvh_.reset();
    fill_.reset();
    return;
  }
  bvh_ = std::make_unique<MeshBvh>(mesh_->loaded.mesh);
  fill_ = std::make_unique<BrushFill>(mesh_->loaded.mesh, mesh_->topology);
  touched_.assign(mesh_->loaded.mesh.F.size(), 0);
}

std::optional<RayHit> BrushTool::pick(const Ray& ray) const {
  if (!bvh_) return std::nullopt;
  return bvh_->raycast(ray.origin, ray.direction);
}

void BrushTool::begin(EditorState& state, bool erase) {
  if (!bvh_ || state.brush.mode == BrushMode::Off || state.mesh != mesh_) return;
  stroking_ = true;
  stroke_ = StrokeEdit{};
  stroke_.mask = state.brush.mode == BrushMode::NoSeam ? MaskKind::NoSeam : MaskKind::NoDeform;
  stroke_.after = erase ? 0 : 1;
}

bool BrushTool::paint(EditorState& state, const Ray& ray) {
  if (!stroking_) return false;
  const std::optional<RayHit> hit = pick(ray);
  if (!hit) return false;
  std::vector<uint8_t>& mask = stroke_.mask == MaskKind::NoSeam ? state.constraints.noSeam : state.constraints.noDeform;
  bool changed = false;
  for (int f : fill_->facesWithin(hit->face, hit->point, state.brush.radius)) {
    if (mask[f] == stroke_.after) continue;
    if (!touched_[f]) {
      touched_[f] = 1;
      stroke_.faces.push_back(f);
      stroke_.before.push_back(mask[f]);
    }
    mask[f] = stroke_.after;
    changed = true;
  }
  if (changed) state.constraintsVersion = newVersion();
  return true;
}

void BrushTool::end(EditorState& state) {
  if (!stroking_) return;
  stroking_ = false;
  for (int f : stroke_.faces) touched_[f] = 0;
  if (stroke_.faces.empty()) return;
  const size_t n = stroke_.faces.size();
  const char* what = stroke_.mask == MaskKind::NoSeam ? "no-seam" : "no-deformation";
  logMessage(state, LogEntry::Level::Info,
             std::string(stroke_.after ? "painted " : "erased ") + std::to_string(n) + " " + what + " faces");
  state.undo.push(std::move(stroke_));
  state.requests.constraintsChanged = true;
}

Vec3 hitNormal(const TriMesh& mesh, const RayHit& hit) { return faceNormal(mesh, hit.face); }

}  // namespace parting
