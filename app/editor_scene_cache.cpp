#include "app/editor_scene_cache.h"

namespace parting {
namespace {

void push(std::vector<double>& k, const Vec3& v) { k.insert(k.end(), {v.x(), v.y(), v.z()}); }

void pushLayer(std::vector<double>& k, const SceneLayer& layer) {
  // Versions are unique per process (newVersion), so they identify the data.
  k.insert(k.end(), {static_cast<double>(reinterpret_cast<uintptr_t>(layer.mesh)),
                     static_cast<double>(layer.geometryVersion), static_cast<double>(layer.faceDataVersion),
                     static_cast<double>(layer.scalarVersion)});
}

void pushParts(std::vector<double>& k, const std::vector<ScenePart>& parts) {
  k.push_back(static_cast<double>(parts.size()));
  for (const ScenePart& p : parts) {
    push(k, p.direction);
    push(k, p.anchor);
    k.insert(k.end(), {p.color.x(), p.color.y(), p.color.z()});
  }
}

std::vector<double> cameraKey(const Camera& camera) {
  const Vec3& t = camera.target;
  const Eigen::Quaterniond& q = camera.orientation;
  return {t.x(), t.y(), t.z(), camera.distance, q.w(), q.x(), q.y(), q.z(), camera.fovYDegrees, camera.sceneRadius};
}

}  // namespace

std::vector<double> sceneKey(const Scene& scene, const Camera& camera, int width, int height) {
  std::vector<double> k = {double(width), double(height)};
  const std::vector<double> c = cameraKey(camera);
  k.insert(k.end(), c.begin(), c.end());
  const ViewSettings& v = scene.view;
  k.insert(k.end(), {double(v.flatShading), double(v.wireframe), double(v.seams), double(v.arrows),
                     double(v.overlays), double(v.violations), double(v.heatMap), v.heatMax, double(v.showDeformed),
                     double(v.showPieces),
                     v.explode, double(v.selectedPart), v.background.x(), v.background.y(), v.background.z()});
  k.push_back(v.buildVolume.has_value());
  if (v.buildVolume) push(k, *v.buildVolume);
  pushLayer(k, scene.original);
  pushLayer(k, scene.deformed);
  pushLayer(k, scene.pieces);
  pushParts(k, scene.parts);
  pushParts(k, scene.deformedParts);
  pushParts(k, scene.pieceParts);
  return k;
}

bool CachedSceneView::draw(Renderer& renderer, const Scene& scene, const Camera& camera, int x, int width,
                           int height) {
  if (width <= 0 || height <= 0) return false;
  if (!surface_ || surface_->width() != width || surface_->height() != height) {
    surface_ = std::make_unique<GlFramebuffer>(gl_, width, height);
    composed_ = std::make_unique<GlFramebuffer>(gl_, width, height);
    key_.clear();
  }
  std::vector<double> key = sceneKey(scene, camera, width, height);
  std::vector<double> cameraNow = cameraKey(camera);
  const bool redraw = key != key_ || preview_;
  const auto start = std::chrono::steady_clock::now();
  if (redraw) {
    const bool moving = !key_.empty() && cameraNow != cameraKey_ && fullCost_ >= slowRedraw_;
    surface_->bind();
    lastDraw_ = renderer.drawSurface(scene, camera, 0, 0, width, height, moving, true);
    preview_ = lastDraw_ == Renderer::SurfaceDraw::Proxy;
    // Arrows and box go on a copy: the surface image stays the base of the
    // next partial pass, and the arrows still hide behind the surface.
    gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, surface_->id());
    gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, composed_->id());
    gl_.BlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT,
                        GL_NEAREST);
    composed_->bind();
    renderer.drawDecorations(scene, camera, 0, 0, width, height);
    key_ = std::move(key);
    cameraKey_ = std::move(cameraNow);
  }
  // The window outside the viewport (behind the panel) shows the background.
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  const Eigen::Vector3f& bg = scene.view.background;
  gl_.ClearColor(bg.x(), bg.y(), bg.z(), 1.0f);
  gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, composed_->id());
  gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  gl_.BlitFramebuffer(0, 0, width, height, x, 0, x + width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  // The drawing's own time (llvmpipe sets up every triangle on this thread;
  // some of the rasterizing may still end in the swap).
  if (redraw && lastDraw_ == Renderer::SurfaceDraw::Full) fullCost_ = std::chrono::steady_clock::now() - start;
  // The cursor follows the mouse every frame; over the copy it costs 48 lines.
  if (scene.view.brush) renderer.drawCursor(*scene.view.brush, camera, x, 0, width, height);
  return redraw;
}

}  // namespace parting
