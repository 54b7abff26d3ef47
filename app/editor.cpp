#include "app/editor.h"

#include "app/editor_imgui_renderer.h"
#include "app/editor_scene_cache.h"
#include "app/editor_script.h"
#include "app/gl_context.h"
#include "app/session_io.h"
#include "app/worker.h"
#include "core/errors.h"
#include "render/renderer.h"
#include "ui/brush_tool.h"
#include "ui/panel.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>

#include <chrono>
#include <ctime>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <optional>
#include <thread>

namespace parting {
namespace {

using Clock = std::chrono::steady_clock;

/// CPU time of the calling thread (the UI thread's own work, llvmpipe's threads excluded).
double threadCpuMilliseconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

std::string jsonArray(const std::vector<float>& values) {
  std::string out = "[";
  for (size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + std::to_string(values[i]);
  return out + "]";
}

/// Everything one editor window owns; the GLFW callbacks reach it through the window's user pointer.
class EditorApp : public ScriptHost {
 public:
  explicit EditorApp(const EditorArgs& args)
      : window_(args.width, args.height, "parting"), renderer_(window_.gl()), sceneView_(window_.gl()) {
    glfwSetWindowUserPointer(window_.window(), this);
    glfwSetKeyCallback(window_.window(), onKey);
    glfwSetScrollCallback(window_.window(), onScroll);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui_ImplGlfw_InitForOpenGL(window_.window(), true);  // chains to the callbacks above
    imguiRenderer_ = std::make_unique<ImGuiGlRenderer>(window_.gl());
    if (!args.script.empty()) script_ = std::make_unique<EditorScript>(EditorScript::load(args.script));
    warmUp();
    open(args.input);
  }
  ~EditorApp() override {
    imguiRenderer_.reset();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }

  int run(const std::string& frameLog);

  // ScriptHost
  EditorState& state() override { return state_; }
  bool workerIdle() const override { return worker_.idle(); }
  /// The scene viewport (right of the panel); script pixels are relative to it.
  Eigen::Vector2i windowSize() const override { return {window_.width() - viewportX(), window_.height()}; }
  void open(const std::string& path) override;
  void stroke(const std::vector<Eigen::Vector2d>& pixels, bool erase) override {
    brush_.begin(state_, erase);
    const Eigen::Vector2i size = windowSize();
    for (const Eigen::Vector2d& p : pixels) brush_.paint(state_, state_.camera.pixelRay(p.x(), p.y(), size.x(), size.y()));
    brush_.end(state_);
  }

 private:
  static void onKey(GLFWwindow* w, int key, int, int action, int mods);
  static void onScroll(GLFWwindow* w, double, double dy) {
    auto* app = static_cast<EditorApp*>(glfwGetWindowUserPointer(w));
    if (!ImGui::GetIO().WantCaptureMouse) app->state_.camera.zoom(dy);
  }
  void warmUp();
  int viewportX() const { return std::min(sceneViewportX(state_), window_.width() / 2); }
  void pullSnapshot();
  void handleRequests();
  void handleMouse();
  void drawFrame();
  void trackEditLatency(const Snapshot& snap);

  /// Response to one edit (a stroke, its undo or redo, or a parameter
  /// change), for the frame log: time until a frame showing a changed labeling is presented (the
  /// edit's start to the end of that frame's swap) and until the worker
  /// has converged for the edited problem (the deliverable "stroke ->
  /// updated labeling latency").
  struct PendingEdit {
    Clock::time_point start;
    bool parameter = false;  ///< a parameter edit (λ, ...), not a stroke
    uint64_t constraintsVersion = 0, optionsVersion = 0;
    std::shared_ptr<const Snapshot> before;  ///< labeling shown when the edit was made
    bool changed = false;
  };

  EditorState state_;
  GlfwWindowContext window_;
  Renderer renderer_;
  CachedSceneView sceneView_;
  std::unique_ptr<ImGuiGlRenderer> imguiRenderer_;
  SceneSync sync_;
  Scene scene_;
  BrushTool brush_;
  OptimizationWorker worker_;
  std::unique_ptr<EditorScript> script_;
  uint64_t shownGeneration_ = 0;
  float glMilliseconds_ = 0.0f;
  Clock::time_point lastPull_{};  ///< when the last snapshot was taken
  double lastX_ = 0, lastY_ = 0;
  bool dragging_ = false;
  std::optional<PendingEdit> pendingEdit_;
  std::optional<PendingEdit> answerToShow_;  ///< the edit whose first answer the next frame shows
  std::vector<float> firstChangeMs_, convergedMs_;                    ///< strokes (and their undo/redo)
  std::vector<float> parameterFirstChangeMs_, parameterConvergedMs_;  ///< parameter edits
  uint64_t optionsVersion_ = 0;  ///< of the parameters last sent to the worker
};

void EditorApp::open(const std::string& path) {
  try {
    openDocument(state_, path);
  } catch (const std::exception& e) {
    logMessage(state_, LogEntry::Level::Error, e.what());
    if (!state_.mesh) openDocument(state_, "");  // never leave the editor without a mesh
  }
  brush_.attach(state_);
  worker_.setMesh(state_.mesh);
  worker_.setOptions(state_.options, optionsVersion_);
  worker_.setConstraints(state_.constraints, state_.constraintsVersion);
  if (state_.snapshot && !state_.snapshot->labels.empty()) {
    worker_.restoreLabeling(state_.snapshot->labels, *state_.snapshot->labelDirections);
  }
  worker_.run();  // live optimization starts at once (Sec 5.3)
}

/// Draws a small scene with every feature on once, so that llvmpipe compiles
/// its shader variants before the first interactive frame instead of in the
/// middle of the session (each first use costs up to ~0.5 s there).
void EditorApp::warmUp() {
  TriMesh tet;
  tet.V = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  tet.F = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const MeshTopology topo = buildTopology(tet);
  Scene scene;
  scene.original.mesh = &tet;
  scene.original.geometryVersion = newVersion();
  const std::vector<int> facePart = {0, 0, 1, 1};
  scene.parts = makeSceneParts(tet, facePart, {Vec3::UnitZ(), -Vec3::UnitZ()});
  scene.original.faceData = packFaceData(topo, facePart, scene.parts, faceNormals(tet), {1, 0, 0, 0}, {0, 1, 0, 0});
  scene.original.faceDataVersion = newVersion();
  scene.original.vertexScalar = {0, 1, 2, 3};
  scene.original.scalarVersion = newVersion();
  scene.view.buildVolume = Vec3(1, 1, 1);
  scene.view.brush = BrushCursor{Vec3::Zero(), Vec3::UnitZ(), 0.2, false};
  Camera camera;
  camera.fit(Vec3::Zero(), Vec3::Ones());
  for (const bool heat : {false, true}) {
    scene.view.heatMap = heat;
    renderer_.draw(scene, camera, viewportX(), 0, window_.width() - viewportX(), window_.height());
  }
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  drawPanel(state_, ImGui::GetIO().DisplaySize.y);
  ImGui::Render();
  imguiRenderer_->render(ImGui::GetDrawData(), window_.width(), window_.height());
  window_.gl().Finish();
}

void EditorApp::onKey(GLFWwindow* w, int key, int, int action, int mods) {
  auto* app = static_cast<EditorApp*>(glfwGetWindowUserPointer(w));
  if (action != GLFW_PRESS || ImGui::GetIO().WantCaptureKeyboard) return;
  int k = 0;
  if (key >= GLFW_KEY_A && key <= GLFW_KEY_Z) k = 'A' + (key - GLFW_KEY_A);
  else if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) k = '0' + (key - GLFW_KEY_0);
  else if (key == GLFW_KEY_SPACE) k = ' ';
  else if (key == GLFW_KEY_LEFT_BRACKET) k = '[';
  else if (key == GLFW_KEY_RIGHT_BRACKET) k = ']';
  else if (key == GLFW_KEY_TAB) k = '\t';
  else if (key == GLFW_KEY_ESCAPE) k = 27;
  else if (key == GLFW_KEY_F1) k = 'H';
  else return;
  applyShortcut(app->state_, k, mods & GLFW_MOD_CONTROL, mods & GLFW_MOD_SHIFT);
}

void EditorApp::pullSnapshot() {
  if (worker_.generation() == shownGeneration_) return;
  // A new labeling means a scene redraw, which on llvmpipe costs ~200 ms for a
  // 270k-face mesh. Taking snapshots at most once per 4 redraw costs leaves
  // most frames cheap (cached scene), so the panel stays responsive while the
  // worker publishes every 30 ms; on a GPU the cost is ~1 ms and every
  // snapshot is taken.
  // Until an edit's first answer is on screen, every snapshot is taken: that
  // answer is what the user waits for. Not for long: an edit that changes
  // nothing would otherwise redraw on every snapshot until the search settles.
  const auto now = Clock::now();
  const bool awaitingAnswer =
      pendingEdit_ && !pendingEdit_->changed && now - pendingEdit_->start < std::chrono::seconds(2);
  if (!awaitingAnswer && now - lastPull_ < 4 * sceneView_.fullRedrawCost()) return;
  lastPull_ = now;
  std::shared_ptr<const Snapshot> snap = worker_.latest();
  shownGeneration_ = snap->generation;
  // Keep a restored session's labeling on screen until the worker has its own.
  const bool keepRestored = state_.snapshot && !state_.snapshot->labels.empty() && snap->labels.empty();
  if (!keepRestored) state_.snapshot = snap;
  trackEditLatency(*snap);
  for (const LogEntry& e : snap->messages) {
    if (e.sequence <= state_.lastWorkerMessage) continue;
    state_.log.push_back(e);
    state_.lastWorkerMessage = e.sequence;
  }
}

void EditorApp::trackEditLatency(const Snapshot& snap) {
  if (!pendingEdit_ || snap.constraintsVersion != pendingEdit_->constraintsVersion ||
      snap.optionsVersion != pendingEdit_->optionsVersion)
    return;
  const Snapshot* before = pendingEdit_->before.get();
  // An empty labeling (sets being recomputed) is not shown: the old one stays on screen.
  if (!pendingEdit_->changed && before && !snap.labels.empty() && snap.labels != before->labels) {
    pendingEdit_->changed = true;
    answerToShow_ = *pendingEdit_;  // timed when the frame showing it is presented
  }
  if (snap.converged) {
    const float ms = std::chrono::duration<float, std::milli>(Clock::now() - pendingEdit_->start).count();
    (pendingEdit_->parameter ? parameterConvergedMs_ : convergedMs_).push_back(ms);
    pendingEdit_.reset();
  }
}

void EditorApp::handleRequests() {
  EditorRequests& r = state_.requests;
  // Snapshots echo both versions, so a stale "converged" one is never taken for the edit's.
  if (r.optionsChanged) optionsVersion_ = newVersion();
  if (r.constraintsChanged || r.optionsChanged) {
    pendingEdit_ = PendingEdit{Clock::now(), !r.constraintsChanged, state_.constraintsVersion, optionsVersion_,
                               state_.snapshot, false};
  }
  auto guarded = [&](const char* what, const std::function<void()>& f) {
    try {
      f();
    } catch (const std::exception& e) {
      logMessage(state_, LogEntry::Level::Error, std::string(what) + ": " + e.what());
    }
  };
  if (!r.openMesh.empty()) guarded("open", [&] { open(r.openMesh == "<default>" ? "" : r.openMesh); });
  if (!r.openSession.empty()) guarded("open session", [&] { open(r.openSession); });
  if (!r.saveSession.empty()) {
    guarded("save", [&] {
      saveSession(r.saveSession, sessionFromState(state_, r.saveSession));
      state_.sessionPath = r.saveSession;
      logMessage(state_, LogEntry::Level::Info, "saved session " + r.saveSession);
    });
  }
  if (r.optionsChanged) worker_.setOptions(state_.options, optionsVersion_, true);
  // Continue from the current labeling (no restart), in the same edit as the constraints.
  if (r.constraintsChanged) worker_.setConstraints(state_.constraints, state_.constraintsVersion, true);
  if (r.restart) worker_.restart();
  if (r.run) worker_.run();
  if (r.stop) worker_.stop();
  if (r.deform) worker_.deform();
  if (r.makePieces) {
    worker_.makePieces();
    state_.view.showPieces = true;
  }
  if (r.stopPieces) worker_.stopPieces();
  if (!r.exportDir.empty()) worker_.exportTo(r.exportDir);
  if (r.fitView) frameFaces(state_, {});
  if (!r.frameFaces.empty()) {
    frameFaces(state_, r.frameFaces);
    state_.framedFaces = r.frameFaces;
    state_.framedVersion = newVersion();
  }
  if (r.standardView == "part") {
    const Snapshot* snap = state_.snapshot.get();
    const int p = std::max(state_.selectedPart, 0);
    if (snap && snap->parts && p < static_cast<int>(snap->parts->directions.size()))
      viewFromDirection(state_.camera, snap->parts->directions[p]);
  } else if (!r.standardView.empty()) {
    setStandardView(state_.camera, r.standardView);
  }
  const bool quit = r.quit;
  r = EditorRequests{};
  r.quit = quit;
}

void EditorApp::handleMouse() {
  GLFWwindow* w = window_.window();
  double x = 0, y = 0;
  glfwGetCursorPos(w, &x, &y);
  int winW = 0, winH = 0;
  glfwGetWindowSize(w, &winW, &winH);
  // Window coordinates -> framebuffer pixels (HiDPI).
  const double sx = double(window_.width()) / std::max(winW, 1), sy = double(window_.height()) / std::max(winH, 1);
  const int x0 = viewportX();
  const Ray ray = state_.camera.pixelRay(x * sx - x0, y * sy, window_.width() - x0, window_.height());
  const bool overUi = ImGui::GetIO().WantCaptureMouse;
  const bool left = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  const bool pan = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                   glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
  const bool shift = glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
  const bool brushOn = state_.brush.mode != BrushMode::Off && state_.mesh;
  scene_.view.brush.reset();
  if (brushOn && !overUi) {
    if (const auto hit = brush_.pick(ray)) {
      scene_.view.brush = BrushCursor{hit->point, hitNormal(state_.mesh->loaded.mesh, *hit), state_.brush.radius, shift};
    }
  }
  if (!left && brush_.stroking()) brush_.end(state_);
  if ((left || pan) && !dragging_ && !overUi) {
    dragging_ = true;
    if (left && brushOn) brush_.begin(state_, shift);
  } else if (!left && !pan) {
    dragging_ = false;
  }
  if (dragging_) {
    const double dx = (x - lastX_) * sx, dy = (y - lastY_) * sy;
    if (brush_.stroking()) brush_.paint(state_, ray);
    else if (left) state_.camera.orbit(dx, dy, window_.height());
    else if (pan) state_.camera.pan(dx, dy, window_.height());
  }
  lastX_ = x;
  lastY_ = y;
}

void EditorApp::drawFrame() {
  const auto t0 = Clock::now();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  drawPanel(state_, size.y);
  drawHelpWindow(state_);
  drawLegendLabels(state_, float(viewportX()), size.x - viewportX(), size.y);
  ImGui::Render();
  handleMouse();
  sync_.update(state_, scene_);
  window_.gl().BindFramebuffer(GL_FRAMEBUFFER, 0);
  const auto t1 = Clock::now();
  const bool redrawn =
      sceneView_.draw(renderer_, scene_, state_.camera, viewportX(), window_.width() - viewportX(), window_.height());
  const auto t2 = Clock::now();
  imguiRenderer_->render(ImGui::GetDrawData(), window_.width(), window_.height());
  const auto t3 = Clock::now();
  window_.swapBuffers();
  const auto t4 = Clock::now();
  glMilliseconds_ = std::chrono::duration<float, std::milli>(t4 - t1).count();
  if (std::getenv("PARTING_FRAME_DEBUG")) {
    auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    std::fprintf(stderr, "frame: ui %.1f scene %.1f%s imgui %.1f swap %.1f ms\n", ms(t0, t1), ms(t1, t2),
                 redrawn ? "" : " (cached)", ms(t2, t3), ms(t3, t4));
  }
}

int EditorApp::run(const std::string& frameLog) {
  const auto start = Clock::now();
  std::vector<float> frameTimes, uiTimes, cpuTimes, orbitTimes;
  while (!glfwWindowShouldClose(window_.window()) && !state_.requests.quit) {
    const auto t0 = Clock::now();
    const double cpu0 = threadCpuMilliseconds();
    glfwPollEvents();
    pullSnapshot();
    const bool orbiting = script_ && script_->orbiting();  // this frame draws a turned camera
    if (script_) {
      script_->tick(*this, std::chrono::duration<double>(t0 - start).count());
      if (script_->finished()) state_.requests.quit = true;
    }
    handleRequests();
    drawFrame();
    if (answerToShow_) {
      const float ms = std::chrono::duration<float, std::milli>(Clock::now() - answerToShow_->start).count();
      (answerToShow_->parameter ? parameterFirstChangeMs_ : firstChangeMs_).push_back(ms);
      answerToShow_.reset();
    }
    const float ms = std::chrono::duration<float, std::milli>(Clock::now() - t0).count();
    state_.frames.add(ms);
    frameTimes.push_back(ms);
    if (orbiting) orbitTimes.push_back(ms);
    uiTimes.push_back(ms - glMilliseconds_);
    cpuTimes.push_back(static_cast<float>(threadCpuMilliseconds() - cpu0));
    // Without vsync (Xvfb) cap at ~60 Hz so the UI leaves the cores to the worker.
    const auto budget = std::chrono::milliseconds(16);
    if (Clock::now() - t0 < budget) std::this_thread::sleep_for(budget - (Clock::now() - t0));
  }
  if (!frameLog.empty()) {
    // The first frames map the window and upload the mesh: not interactive yet.
    constexpr size_t kWarmupFrames = 3;
    auto sortedTail = [&](const std::vector<float>& v) {
      std::vector<float> out(v.begin() + std::min(kWarmupFrames, v.size()), v.end());
      std::sort(out.begin(), out.end());
      return out;
    };
    const std::vector<float> sorted = sortedTail(frameTimes), ui = sortedTail(uiTimes), cpu = sortedTail(cpuTimes);
    auto at = [&](double p) { return sorted.empty() ? 0.0f : sorted[size_t(p * (sorted.size() - 1))]; };
    auto uiAt = [&](double p) { return ui.empty() ? 0.0f : ui[size_t(p * (ui.size() - 1))]; };
    std::sort(orbitTimes.begin(), orbitTimes.end());
    const std::vector<float>& orbit = orbitTimes;
    auto orbitAt = [&](double p) { return orbit.empty() ? 0.0f : orbit[size_t(p * (orbit.size() - 1))]; };
    std::ofstream out(frameLog);
    out << "{\"warmup_frames\": " << kWarmupFrames << ", \"frames\": " << sorted.size() << ", \"p50_ms\": " << at(0.5) << ", \"p99_ms\": " << at(0.99)
        << ", \"max_ms\": " << (sorted.empty() ? 0.0f : sorted.back()) << ", \"ui_p50_ms\": " << uiAt(0.5)
        << ", \"ui_p99_ms\": " << uiAt(0.99) << ", \"ui_max_ms\": " << (ui.empty() ? 0.0f : ui.back())
        << ", \"cpu_p99_ms\": " << (cpu.empty() ? 0.0f : cpu[size_t(0.99 * (cpu.size() - 1))])
        << ", \"orbit_frames\": " << orbit.size() << ", \"orbit_p50_ms\": " << orbitAt(0.5)
        << ", \"orbit_p99_ms\": " << orbitAt(0.99) << ", \"orbit_max_ms\": " << (orbit.empty() ? 0.0f : orbit.back())
        << ", \"edit_first_change_ms\": " << jsonArray(firstChangeMs_)
        << ", \"edit_converged_ms\": " << jsonArray(convergedMs_)
        << ", \"parameter_first_change_ms\": " << jsonArray(parameterFirstChangeMs_)
        << ", \"parameter_converged_ms\": " << jsonArray(parameterConvergedMs_) << "}\n";
  }
  if (script_ && script_->failed()) {
    std::fprintf(stderr, "parting: %s\n", script_->error().c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int runEditor(const EditorArgs& args) {
  try {
    EditorApp app(args);
    return app.run(args.frameLog);
  } catch (const NoDisplayError&) {
    if (args.noDisplayFallback) {
      std::fprintf(stderr, "parting: no display available: running the headless job instead\n");
      return args.noDisplayFallback();
    }
    std::fprintf(stderr, "parting: no display available (try xvfb-run, or `parting screenshot`)\n");
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "parting: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parting: editor: %s\n", e.what());
    return 1;
  }
}

}  // namespace parting
