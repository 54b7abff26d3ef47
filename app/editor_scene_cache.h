// The editor's 3D view, re-rendered only when something it shows changed.
// On llvmpipe (Xvfb, CI, machines without a GPU) vertex processing runs on
// the calling thread: a 270k-face mesh costs ~200 ms per draw, so redrawing
// it every frame would make the panel itself respond at 5 Hz. The scene is
// drawn into an offscreen framebuffer; frames where the camera, the view
// settings, the brush cursor and the scene's data versions are unchanged
// only copy it to the window (style guide 7: dirty flags).
#pragma once

#include "render/camera.h"
#include "render/gl_objects.h"
#include "render/renderer.h"
#include "render/scene.h"

#include <memory>
#include <vector>

namespace parting {

class CachedSceneView {
 public:
  explicit CachedSceneView(const GlApi& gl) : gl_(gl) {}
  /// Draws `scene` into the window's framebuffer at (x, 0) with size
  /// width x height; returns true if the scene was re-rendered (false: copied).
  bool draw(Renderer& renderer, const Scene& scene, const Camera& camera, int x, int width, int height);

 private:
  const GlApi& gl_;
  std::unique_ptr<GlFramebuffer> target_;
  std::vector<double> key_;  ///< what the cached image shows
};

/// Everything a rendered image of `scene` depends on, flattened (equal keys =
/// equal images). Any new field of ViewSettings or Camera must be added here.
std::vector<double> sceneKey(const Scene& scene, const Camera& camera, int width, int height);

}  // namespace parting
