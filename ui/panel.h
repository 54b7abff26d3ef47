// The editor's ImGui panel over EditorState: file actions, the parameters of
// PipelineOptions (the same struct the CLI fills), run control and progress,
// statistics, the part list, the view and brush settings, the message log,
// and the keyboard shortcuts with their help window. Widgets only: no
// backend, no GLFW; actions become EditorState::requests for the app.
#pragma once

#include "ui/editor_state.h"

#include <vector>

namespace parting {

/// Width of the panel in pixels; the scene is drawn to its right.
constexpr int kPanelWidth = 380;
/// Left edge of the scene viewport: kPanelWidth when the panel is shown, else 0.
inline int sceneViewportX(const EditorState& state) { return state.showPanel ? kPanelWidth : 0; }

/// Draws the main panel window (left side, `height` pixels tall).
void drawPanel(EditorState& state, float height);
/// Draws the shortcut help window when state.showHelp is set.
void drawHelpWindow(EditorState& state);
/// Draws the heat-map legend labels (min/max) next to the renderer's bar in
/// the scene viewport starting at x0, `width` x `height` pixels.
void drawLegendLabels(const EditorState& state, float x0, float width, float height);

/// A keyboard shortcut; `key` is an uppercase letter, a digit or one of
/// ' ', '[', ']', '\t', 27 (Esc), 'H'.
struct Shortcut {
  int key;
  bool ctrl;
  bool shift;
  const char* keys;         ///< as shown in the help window
  const char* description;
};

/// Every shortcut, in help-window order.
const std::vector<Shortcut>& shortcuts();
/// Performs the shortcut for a key press; returns false if none matches.
bool applyShortcut(EditorState& state, int key, bool ctrl, bool shift);

}  // namespace parting
