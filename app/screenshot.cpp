#include "app/screenshot.h"

#include "app/editor_imgui_renderer.h"
#include "app/gl_context.h"
#include "app/session_io.h"
#include "app/worker.h"
#include "core/errors.h"
#include "render/image.h"
#include "render/renderer.h"
#include "ui/panel.h"

#include <imgui.h>
#include <stb_image_write.h>

#include <chrono>
#include <cstdio>
#include <thread>

namespace parting {
namespace {

/// --view: the whole model framed, seen from `name` (a session's own camera
/// is kept only without --view).
void applyViewName(EditorState& state, const std::string& name) {
  if (name.empty()) return;
  frameFaces(state, {});
  if (name == "part") {
    const Snapshot* snap = state.snapshot.get();
    const int p = state.selectedPart >= 0 ? state.selectedPart : 0;
    if (snap && snap->parts && p < static_cast<int>(snap->parts->directions.size())) {
      viewFromDirection(state.camera, snap->parts->directions[p]);
    }
    return;
  }
  if (!setStandardView(state.camera, name)) throw InputError("--view: unknown view '" + name + "'");
}

/// --pieces: the editor's own worker makes the solids, exactly as the
/// Pieces button does: from the document's labeling, or from a fresh
/// optimization run to convergence when it has none or when `refit` (the
/// process changed between print and the others, so its labels no longer
/// fit the candidate sets).
void makePiecesHeadless(EditorState& state, bool refit) {
  if (state.options.process == Process::Surface)
    throw InputError("--pieces: the surface process makes no solids (use --process mold, mill or print)");
  WorkerOptions options;
  options.autoDeform = false;
  OptimizationWorker worker(options);
  worker.setMesh(state.mesh);
  worker.setOptions(state.options);
  worker.setConstraints(state.constraints, state.constraintsVersion);
  const Snapshot* document = state.snapshot.get();
  const bool labelled = !refit && document && !document->labels.empty() && document->labelDirections;
  if (labelled) worker.restoreLabeling(document->labels, *document->labelDirections);
  else worker.run();
  bool asked = false;
  while (true) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!worker.idle()) continue;
    const std::shared_ptr<const Snapshot> snap = worker.latest();
    // Nothing else edits this worker, so any error (or a cancel) ends the wait.
    for (const LogEntry& e : snap->messages)
      if (e.level == LogEntry::Level::Error) throw std::runtime_error(e.text);
    if (snap->stage == "error" || snap->stage == "cancelled")
      throw std::runtime_error("making the pieces stopped (" + snap->stage + ")");
    if (!asked && (labelled || snap->converged)) {
      worker.makePieces();
      asked = true;
    } else if (asked && snap->pieces && !snap->piecesStale) {
      state.snapshot = snap;
      state.view.showPieces = true;
      return;
    }
  }
}

Image renderHeadless(EditorState& state, const ScreenshotArgs& args) {
  auto context = createOsMesaContext(args.width, args.height);
  const GlApi& gl = context->gl();
  Renderer renderer(gl);
  SceneSync sync;
  Scene scene;
  sync.update(state, scene);
  if (!args.panel) {
    renderer.draw(scene, state.camera, args.width, args.height);
    return readFramebuffer(gl, args.width, args.height);
  }
  // No platform backend headless: size and time are set by hand, and a few
  // frames are run so that windows settle their layout before the capture.
  ImGuiContext* imgui = ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.DisplaySize = ImVec2(static_cast<float>(args.width), static_cast<float>(args.height));
  io.DeltaTime = 1.0f / 60.0f;
  Image image;
  {
    ImGuiGlRenderer imguiRenderer(gl);
    const int x0 = std::min(sceneViewportX(state), args.width / 2);
    for (int frame = 0; frame < 3; ++frame) {
      ImGui::NewFrame();
      drawPanel(state, io.DisplaySize.y);
      drawLegendLabels(state, float(x0), float(args.width - x0), io.DisplaySize.y);
      ImGui::Render();
      renderer.draw(scene, state.camera, x0, 0, args.width - x0, args.height);
      imguiRenderer.render(ImGui::GetDrawData(), args.width, args.height);
    }
    image = readFramebuffer(gl, args.width, args.height);
  }
  ImGui::DestroyContext(imgui);
  return image;
}

}  // namespace

int runScreenshot(const ScreenshotArgs& args) {
  try {
    if (args.width < 16 || args.height < 16 || args.width > 8192 || args.height > 8192) {
      throw InputError("--size: width and height must be 16..8192");
    }
    EditorState state;
    openDocument(state, args.input);
    const bool printBefore = state.options.process == Process::Print;
    if (!args.process.empty()) {
      const std::optional<Process> process = parseProcess(args.process);
      if (!process) throw InputError("--process: unknown process '" + args.process + "' (mold, mill, print or surface)");
      state.options.process = *process;
    }
    const bool refit = printBefore != (state.options.process == Process::Print);
    if (args.exploded >= 0) state.view.explode = std::min(args.exploded, 1.0f);
    if (args.heatMap) state.view.heatMap = true;
    if (args.pieces) makePiecesHeadless(state, refit);
    applyViewName(state, args.view);
    if (args.pieces && args.view.empty()) frameFaces(state, {});  // the document's view direction, framing the exploded pieces
    const Image image = renderHeadless(state, args);
    if (!stbi_write_png(args.output.c_str(), image.width, image.height, 4, image.rgba.data(), image.width * 4)) {
      throw InputError(args.output, "cannot write PNG");
    }
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "parting: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parting: screenshot: %s\n", e.what());
    return 1;
  }
}

}  // namespace parting
