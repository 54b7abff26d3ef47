// `parting screenshot MESH|SESSION -o shot.png [--size WxH] [--view NAME]
// [--exploded T] [--panel]`: renders the editor's scene (optionally with its
// ImGui panel) into an OSMesa context, without a window or a display, and
// writes a PNG.
#pragma once

#include <string>

namespace parting {

struct ScreenshotArgs {
  std::string input;               ///< mesh or session file; "" = built-in model
  std::string output = "shot.png"; ///< PNG to write
  int width = 1280;                ///< pixels
  int height = 800;                ///< pixels
  std::string view;                ///< "+x".."-z", "iso", "part" (selected part's direction), model framed; "" = session's camera (iso for a mesh)
  float exploded = -1.0f;          ///< exploded-view amount 0..1; negative = the session's value
  bool panel = false;              ///< draw the ImGui panel too
  bool heatMap = false;            ///< colour by the heat map: displacement, or the mill's unreachable depth on pieces
  bool pieces = false;             ///< show the process's solids, made as the editor's Pieces button makes them
  std::string process;             ///< "mold", "mill", "print", "surface": overrides the document's; "" = keep
};

/// Exit code: 0 written, 2 bad input, 1 rendering failed. Prints one line on error.
int runScreenshot(const ScreenshotArgs& args);

}  // namespace parting
