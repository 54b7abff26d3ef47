// A minimal PNG encoder for 16-bit greyscale images (stb_image_write, which
// the renderer uses, writes 8 bits only). One IHDR, one zlib-compressed IDAT
// with filter 0 (None) on every row, IEND; CRCs and deflate from zlib.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace parting {

/// Writes a width x height greyscale image with 16-bit samples (row-major,
/// row 0 at the top) to `path`, atomically (temporary name, then rename).
/// Throws InputError naming the file when it cannot be written.
void writePng16(const std::string& path, int width, int height, const std::vector<uint16_t>& pixels);

/// The PNG file's bytes (the same as writePng16 writes).
std::vector<unsigned char> encodePng16(int width, int height, const std::vector<uint16_t>& pixels);

}  // namespace parting
