// OSMesa provider: a core-profile context on llvmpipe (Mesa 22: asking for
// 3.3 core gives 4.5 core) that renders into a buffer in memory.
// glcorearb.h (through gl_context.h) must come before osmesa.h's GL/gl.h:
// otherwise gl.h claims GL 1.1 and glcorearb.h skips its 1.1 typedefs.
#include "app/gl_context.h"

#include <GL/osmesa.h>

#include <stdexcept>
#include <vector>

namespace parting {
namespace {

class OsMesaContext : public GlContext {
 public:
  OsMesaContext(int width, int height) : width_(width), height_(height) {
    const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 8,
                              OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                              OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    context_ = OSMesaCreateContextAttribs(attributes, nullptr);
    if (!context_) throw std::runtime_error("OSMesa: cannot create a 3.3 core context");
    buffer_.resize(static_cast<size_t>(width) * height * 4);
    makeCurrent();
    gl_ = loadGlApi([](const char* name) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); });
  }
  ~OsMesaContext() override { OSMesaDestroyContext(context_); }
  const GlApi& gl() const override { return gl_; }
  void makeCurrent() override {
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_)) {
      throw std::runtime_error("OSMesa: cannot make the context current");
    }
  }
  int width() const override { return width_; }
  int height() const override { return height_; }

 private:
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;
  int width_, height_;
  GlApi gl_;
};

}  // namespace

std::unique_ptr<GlContext> createOsMesaContext(int width, int height) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    throw std::runtime_error("OSMesa: invalid size " + std::to_string(width) + "x" + std::to_string(height));
  }
  return std::make_unique<OsMesaContext>(width, height);
}

}  // namespace parting
