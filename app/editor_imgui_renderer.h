// Draws ImGui's draw data with parting's own GL function table instead of
// imgui_impl_opengl3: that backend loads GL through libGL/GLX, which reaches
// no context in an OSMesa-only process (headless `screenshot --panel`). One
// renderer for the window and the headless path keeps both identical.
#pragma once

#include "render/gl_api.h"
#include "render/gl_objects.h"

struct ImDrawData;

namespace parting {

class ImGuiGlRenderer {
 public:
  /// Uploads the current ImGui context's font atlas; needs the GL context current.
  explicit ImGuiGlRenderer(const GlApi& gl);
  /// Draws over the bound framebuffer of fbWidth x fbHeight pixels.
  void render(const ImDrawData* data, int fbWidth, int fbHeight);

 private:
  const GlApi& gl_;
  GlProgram program_;
  GlVertexArray vao_;
  GlBuffer vertices_, indices_;
  GlTexture2D font_;
};

}  // namespace parting
