// Where GL contexts come from. render/ only needs a current context and its
// function table; this interface hides whether that is a GLFW window or an
// OSMesa buffer, so an EGL provider can replace OSMesa (dropped in Mesa 25.1)
// without touching render/.
#pragma once

#include "render/gl_api.h"

#include <memory>
#include <stdexcept>
#include <string>

struct GLFWwindow;

namespace parting {

class GlContext {
 public:
  virtual ~GlContext() = default;
  /// Function table of this context (valid while the context lives).
  virtual const GlApi& gl() const = 0;
  virtual void makeCurrent() = 0;
  /// Framebuffer size in pixels.
  virtual int width() const = 0;
  virtual int height() const = 0;
};

/// Headless 3.3 core context rendering into a width x height RGBA buffer in
/// memory. Throws std::runtime_error if OSMesa cannot create it.
std::unique_ptr<GlContext> createOsMesaContext(int width, int height);

/// Thrown when no window can be opened at all (no X11/Wayland display).
class NoDisplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A window with a 3.3 core context (GLFW). Owns glfwInit/glfwTerminate.
class GlfwWindowContext : public GlContext {
 public:
  /// Throws NoDisplayError without a display, std::runtime_error when the context fails.
  GlfwWindowContext(int width, int height, const std::string& title);
  ~GlfwWindowContext() override;
  const GlApi& gl() const override { return gl_; }
  void makeCurrent() override;
  int width() const override;
  int height() const override;
  GLFWwindow* window() const { return window_; }
  void swapBuffers();

 private:
  GLFWwindow* window_ = nullptr;
  GlApi gl_;
};

}  // namespace parting
