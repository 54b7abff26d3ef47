// The editor's 3D view, re-rendered only when something it shows changed.
// On llvmpipe (Xvfb, CI, machines without a GPU) vertex processing runs on
// the calling thread: a 270k-face mesh costs ~200 ms per draw, so redrawing
// it every frame would make the panel itself respond at 5 Hz. The scene is
// drawn into an offscreen framebuffer; frames where the camera, the view
// settings and the scene's data versions are unchanged only copy it to the
// window (style guide 7: dirty flags). The brush cursor is drawn over the
// copy, so moving it re-renders nothing. While the camera moves and a full
// redraw is slow (> 30 ms: a large mesh on llvmpipe), frames draw the mesh's
// coarse proxy (render/display_proxy.h); the first frame the camera is still
// draws the full mesh. When only per-face words changed (a stroke's
// overlay, a local relabeling), only those faces are drawn over the kept
// surface (Renderer::drawSurface), so showing a stroke's answer costs what
// the stroke changed, not the mesh.
#pragma once

#include "render/camera.h"
#include "render/gl_objects.h"
#include "render/renderer.h"
#include "render/scene.h"

#include <chrono>
#include <memory>
#include <vector>

namespace parting {

class CachedSceneView {
 public:
  /// `slowRedraw`: a full redraw slower than this makes moving-camera frames
  /// use the proxy (llvmpipe: ~60-100 ms at 400k faces; a GPU: ~1 ms, never).
  explicit CachedSceneView(const GlApi& gl, std::chrono::milliseconds slowRedraw = std::chrono::milliseconds(30))
      : gl_(gl), slowRedraw_(slowRedraw) {}
  /// Draws `scene` into the window's framebuffer at (x, 0) with size
  /// width x height; returns true if the scene was re-rendered (false: copied).
  bool draw(Renderer& renderer, const Scene& scene, const Camera& camera, int x, int width, int height);
  /// Wall time of the last full (not proxy) redraw and copy on the calling
  /// thread: about what a new labeling costs to show.
  std::chrono::steady_clock::duration fullRedrawCost() const { return fullCost_; }
  /// How the last redraw drew the surface (a stroke's frames draw only the changed faces).
  Renderer::SurfaceDraw lastSurfaceDraw() const { return lastDraw_; }

 private:
  const GlApi& gl_;
  std::chrono::milliseconds slowRedraw_;
  std::unique_ptr<GlFramebuffer> surface_;   ///< the surface pass alone (colour + depth), updated in place
  std::unique_ptr<GlFramebuffer> composed_;  ///< surface + arrows, box, legend: what the window shows
  std::vector<double> key_;  ///< what the cached image shows
  std::vector<double> cameraKey_;  ///< the camera it was drawn with
  bool preview_ = false;     ///< the cached image is the proxy's
  Renderer::SurfaceDraw lastDraw_ = Renderer::SurfaceDraw::Full;
  std::chrono::steady_clock::duration fullCost_{};
};

/// Everything a rendered image of `scene` depends on, flattened (equal keys =
/// equal images), the brush cursor excepted (drawn over the cached image).
/// Any new field of ViewSettings or Camera must be added here.
std::vector<double> sceneKey(const Scene& scene, const Camera& camera, int width, int height);

}  // namespace parting
