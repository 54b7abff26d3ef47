// The constraint brush (Sec 5.3): paints "no seam" or "no deformation" faces
// under the cursor, erases with a modifier, records each stroke for undo.
// Picking is core/picking.h (CPU BVH + flood fill), so this runs without GL.
#pragma once

#include "core/picking.h"
#include "render/camera.h"
#include "ui/editor_state.h"

#include <memory>
#include <optional>

namespace parting {

class BrushTool {
 public:
  /// Builds the BVH for the state's mesh (call after every mesh change; ~0.4 s for 400k faces).
  void attach(const EditorState& state);
  bool attached() const { return bvh_ != nullptr; }
  /// The surface point under a ray (for the cursor), nullopt on a miss.
  std::optional<RayHit> pick(const Ray& ray) const;
  /// Starts a stroke on the current brush mask; `erase` writes 0 instead of 1.
  void begin(EditorState& state, bool erase);
  /// Paints the disc of the brush radius around the ray's hit; returns false on a miss.
  bool paint(EditorState& state, const Ray& ray);
  /// Ends the stroke: records it for undo and asks the worker to continue
  /// from the current labeling with the new constraints.
  void end(EditorState& state);
  bool stroking() const { return stroking_; }

 private:
  std::shared_ptr<const PreparedMesh> mesh_;
  std::unique_ptr<MeshBvh> bvh_;
  std::unique_ptr<BrushFill> fill_;
  bool stroking_ = false;
  StrokeEdit stroke_;
  std::vector<uint8_t> touched_;  ///< faces already recorded in this stroke
};

/// The hit point's normal (interpolated from the face).
Vec3 hitNormal(const TriMesh& mesh, const RayHit& hit);

}  // namespace parting
