#include "core/png16.h"

#include "core/errors.h"

#include <zlib.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace parting {

namespace {

void put32(std::vector<unsigned char>& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<unsigned char>(v >> shift));
}

// A chunk: length, type, data, CRC-32 of type and data (PNG spec, 5.3).
void chunk(std::vector<unsigned char>& out, const char type[4], const std::vector<unsigned char>& data) {
  put32(out, static_cast<uint32_t>(data.size()));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  const uLong crc = crc32(0L, out.data() + start, static_cast<uInt>(out.size() - start));
  put32(out, static_cast<uint32_t>(crc));
}

}  // namespace

std::vector<unsigned char> encodePng16(int width, int height, const std::vector<uint16_t>& pixels) {
  if (width <= 0 || height <= 0 || pixels.size() != static_cast<size_t>(width) * height)
    throw std::invalid_argument("encodePng16: pixel count does not match the size");
  // Raw scanlines: a filter-type byte (0) then big-endian samples.
  std::vector<unsigned char> raw;
  raw.reserve(static_cast<size_t>(height) * (1 + 2 * static_cast<size_t>(width)));
  for (int row = 0; row < height; ++row) {
    raw.push_back(0);
    for (int col = 0; col < width; ++col) {
      const uint16_t v = pixels[static_cast<size_t>(row) * width + col];
      raw.push_back(static_cast<unsigned char>(v >> 8));
      raw.push_back(static_cast<unsigned char>(v & 0xff));
    }
  }
  uLongf packedSize = compressBound(static_cast<uLong>(raw.size()));
  std::vector<unsigned char> packed(packedSize);
  if (compress2(packed.data(), &packedSize, raw.data(), static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw std::runtime_error("encodePng16: zlib compression failed");
  packed.resize(packedSize);

  std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<unsigned char> header;
  put32(header, static_cast<uint32_t>(width));
  put32(header, static_cast<uint32_t>(height));
  header.insert(header.end(), {16, 0, 0, 0, 0});  // bit depth 16, greyscale, deflate, filter 0, no interlace
  chunk(png, "IHDR", header);
  chunk(png, "IDAT", packed);
  chunk(png, "IEND", {});
  return png;
}

void writePng16(const std::string& path, int width, int height, const std::vector<uint16_t>& pixels) {
  const std::vector<unsigned char> png = encodePng16(width, height, pixels);
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError(path, "cannot write");
  const bool ok = std::fwrite(png.data(), 1, png.size(), f) == png.size();
  if (std::fclose(f) != 0 || !ok) throw InputError(path, "write failed");
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path, "cannot rename into place: " + ec.message());
}

}  // namespace parting
