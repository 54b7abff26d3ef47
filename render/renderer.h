// Draws a Scene with a Camera into the currently bound framebuffer (a GLFW
// window's, an OSMesa buffer, or an offscreen GlFramebuffer): the renderer
// does not know which. GPU copies are cached and re-uploaded only when the
// scene's version counters change (positions/indices once per mesh, the
// per-face words when labels or masks change), so frames on a 400k-face
// mesh cost one draw call plus a few small uploads.
#pragma once

#include "render/camera.h"
#include "render/gl_api.h"
#include "render/scene.h"

#include <memory>

namespace parting {

class Renderer {
 public:
  /// Compiles the embedded shaders; `gl` must stay valid and its context current while drawing.
  explicit Renderer(const GlApi& gl);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Clears and draws the scene, with the brush cursor if scene.view.brush is
  /// set, into a width x height viewport of the bound framebuffer.
  void draw(const Scene& scene, const Camera& camera, int width, int height) { draw(scene, camera, 0, 0, width, height); }
  /// Same into the viewport at (x, y) (GL's convention: y from the bottom); the
  /// whole framebuffer is cleared to the background (the editor's panel covers the rest).
  void draw(const Scene& scene, const Camera& camera, int x, int y, int width, int height);
  /// draw() without the brush cursor: what the editor caches, so that moving
  /// the cursor does not re-render the mesh. `moving`: the camera is moving,
  /// and a layer of more than 100k faces may be drawn through its coarse
  /// proxy (render/display_proxy.h; seams and wireframe are left out there).
  /// Returns true if it was (the image then is a preview, to redraw once the
  /// camera stops).
  bool drawScene(const Scene& scene, const Camera& camera, int x, int y, int width, int height, bool moving = false);

  /// How drawSurface drew.
  enum class SurfaceDraw {
    Full,          ///< cleared and drew the whole mesh
    Proxy,         ///< cleared and drew the coarse proxy (moving camera)
    ChangedFaces,  ///< drew only the faces whose per-face word changed, over the last pass
  };
  /// The surface pass of drawScene alone: background and mesh, colour and
  /// depth, no arrows. With `incremental`, when the bound framebuffer is the
  /// one the last full pass drew into and only per-face words changed since
  /// (same layer, camera, view settings and part colours, no exploded view,
  /// at most 50k faces), only those faces are drawn over it: the image equals
  /// a full pass, at a cost that follows the change, not the mesh. The caller
  /// must not have drawn into that framebuffer since.
  SurfaceDraw drawSurface(const Scene& scene, const Camera& camera, int x, int y, int width, int height, bool moving,
                          bool incremental);
  /// Arrows, build volume and heat-map legend, depth-tested against the
  /// surface in the bound framebuffer (drawScene = drawSurface + this).
  void drawDecorations(const Scene& scene, const Camera& camera, int x, int y, int width, int height);
  /// Only the brush cursor, over what the framebuffer holds: it is drawn
  /// without the depth test (it stays visible where the surface hides part of
  /// the circle), so it needs no depth buffer and can go over a copied frame.
  void drawCursor(const BrushCursor& brush, const Camera& camera, int x, int y, int width, int height);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Exploded-view offset of a part (Scene::view.explode in 0..1): along its
/// direction by explode * half the bounding-box diagonal.
Vec3 explodeOffset(const ScenePart& part, float explode, double diagonal);

}  // namespace parting
