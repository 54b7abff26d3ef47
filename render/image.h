// Reading the bound framebuffer back into an RGBA image (screenshots and
// pixel tests). Rows are top-down, alpha forced to 255.
#pragma once

#include "render/gl_api.h"

#include <array>
#include <cstdint>
#include <vector>

namespace parting {

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  ///< width * height * 4 bytes, row 0 at the top

  std::array<uint8_t, 3> pixel(int x, int y) const {
    const size_t i = 4 * (static_cast<size_t>(y) * width + x);
    return {rgba[i], rgba[i + 1], rgba[i + 2]};
  }
};

/// glReadPixels of the bound framebuffer's width x height viewport (pack alignment 1, rows flipped).
Image readFramebuffer(const GlApi& gl, int width, int height);

}  // namespace parting
