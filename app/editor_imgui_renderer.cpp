#include "app/editor_imgui_renderer.h"

#include <imgui.h>

#include <Eigen/Core>

#include <cstdint>

namespace parting {

ImGuiGlRenderer::ImGuiGlRenderer(const GlApi& gl)
    : gl_(gl), program_(gl, "imgui.vert.glsl", "", "imgui.frag.glsl"), vao_(gl), vertices_(gl), indices_(gl),
      font_(gl) {
  ImGuiIO& io = ImGui::GetIO();
  unsigned char* pixels = nullptr;
  int width = 0, height = 0;
  io.Fonts->GetTexDataAsRGBA32(&pixels, &width, &height);
  font_.uploadRgba(width, height, pixels);
  io.Fonts->SetTexID(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(font_.id())));
  io.BackendRendererName = "parting_gl33";
}

void ImGuiGlRenderer::render(const ImDrawData* data, int fbWidth, int fbHeight) {
  if (!data || data->CmdListsCount == 0 || fbWidth <= 0 || fbHeight <= 0) return;
  gl_.Enable(GL_BLEND);
  gl_.BlendEquation(GL_FUNC_ADD);
  gl_.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  gl_.Disable(GL_CULL_FACE);
  gl_.Disable(GL_DEPTH_TEST);
  gl_.Enable(GL_SCISSOR_TEST);
  gl_.Viewport(0, 0, fbWidth, fbHeight);
  const float l = data->DisplayPos.x, r = l + data->DisplaySize.x;
  const float t = data->DisplayPos.y, b = t + data->DisplaySize.y;
  Eigen::Matrix4f projection = Eigen::Matrix4f::Zero();
  projection(0, 0) = 2.0f / (r - l);
  projection(1, 1) = 2.0f / (t - b);
  projection(2, 2) = -1.0f;
  projection(0, 3) = (r + l) / (l - r);
  projection(1, 3) = (t + b) / (b - t);
  projection(3, 3) = 1.0f;
  program_.use();
  program_.set("uProjection", projection);
  program_.set("uTexture", 0);
  const ImVec2 scale = data->FramebufferScale;
  for (int n = 0; n < data->CmdListsCount; ++n) {
    const ImDrawList* list = data->CmdLists[n];
    vertices_.upload(GL_ARRAY_BUFFER, list->VtxBuffer.Data, list->VtxBuffer.Size * sizeof(ImDrawVert),
                     GL_STREAM_DRAW);
    vao_.interleavedAttribute(0, vertices_, 2, GL_FLOAT, false, sizeof(ImDrawVert), offsetof(ImDrawVert, pos));
    vao_.interleavedAttribute(1, vertices_, 2, GL_FLOAT, false, sizeof(ImDrawVert), offsetof(ImDrawVert, uv));
    vao_.interleavedAttribute(2, vertices_, 4, GL_UNSIGNED_BYTE, true, sizeof(ImDrawVert), offsetof(ImDrawVert, col));
    vao_.bind();
    indices_.upload(GL_ELEMENT_ARRAY_BUFFER, list->IdxBuffer.Data, list->IdxBuffer.Size * sizeof(ImDrawIdx),
                    GL_STREAM_DRAW);
    for (int c = 0; c < list->CmdBuffer.Size; ++c) {
      const ImDrawCmd& cmd = list->CmdBuffer[c];
      if (cmd.UserCallback) {
        cmd.UserCallback(list, &cmd);
        continue;
      }
      const float x0 = (cmd.ClipRect.x - l) * scale.x, y0 = (cmd.ClipRect.y - t) * scale.y;
      const float x1 = (cmd.ClipRect.z - l) * scale.x, y1 = (cmd.ClipRect.w - t) * scale.y;
      if (x1 <= x0 || y1 <= y0) continue;
      gl_.Scissor(static_cast<int>(x0), static_cast<int>(fbHeight - y1), static_cast<int>(x1 - x0),
                  static_cast<int>(y1 - y0));
      gl_.ActiveTexture(GL_TEXTURE0);
      gl_.BindTexture(GL_TEXTURE_2D, static_cast<GLuint>(reinterpret_cast<intptr_t>(cmd.TextureId)));
      gl_.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(cmd.ElemCount),
                       sizeof(ImDrawIdx) == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT,
                       reinterpret_cast<const void*>(cmd.IdxOffset * sizeof(ImDrawIdx)));
    }
  }
  gl_.Disable(GL_SCISSOR_TEST);
  gl_.Disable(GL_BLEND);
  gl_.BindVertexArray(0);
}

}  // namespace parting
