// `parting edit [MESH|SESSION] [--script FILE] [--frame-log FILE]`: the
// interactive editor (GLFW window, ImGui panel, live optimization on one
// worker thread). With no display it says so and runs `noDisplayFallback`.
#pragma once

#include <functional>
#include <string>

namespace parting {

struct EditorArgs {
  std::string input;                        ///< mesh or session; "" = built-in default model
  std::string script;                       ///< scripted UI actions (app/editor_script.h); "" = interactive
  /// Write frame-time statistics (JSON) here at exit; "" = none. "p*_ms" are
  /// wall times per frame; "ui_p*_ms" exclude GL submission and present (on
  /// llvmpipe the rasterization), i.e. the UI thread's own work, which the
  /// worker must never block; "cpu_p99_ms" is the UI thread's CPU time per frame;
  /// "edit_first_change_ms" / "edit_converged_ms" list, per stroke (or undo/redo
  /// of one), the time until a frame showing a changed labeling was presented
  /// and until the worker converged for the new constraints;
  /// "parameter_first_change_ms" / "parameter_converged_ms" the same for
  /// parameter edits (λ, γ, ...); "orbit_*" the
  /// frames drawn while a script's `orbit` turned the camera.
  std::string frameLog;
  int width = 1600;                         ///< window size, screen pixels
  int height = 1000;
  std::function<int()> noDisplayFallback;   ///< run instead when no window can be opened (may be empty)
};

/// Exit code: 0 ok, 2 bad input (or no display and no fallback), 1 a script step failed.
int runEditor(const EditorArgs& args);

}  // namespace parting
