// GLFW provider: a window with a 3.3 core context (works under xvfb-run).
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "app/gl_context.h"

#include <cstdio>
#include <stdexcept>

namespace parting {

bool displayAvailable() {
  if (!glfwInit()) return false;
  glfwTerminate();
  return true;
}

GlfwWindowContext::GlfwWindowContext(int width, int height, const std::string& title) {
  glfwSetErrorCallback([](int code, const char* text) { std::fprintf(stderr, "GLFW error %d: %s\n", code, text); });
  if (!glfwInit()) throw NoDisplayError("no display available: cannot open a window");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    glfwTerminate();
    throw std::runtime_error("cannot create a window with an OpenGL 3.3 core context");
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(1);
  gl_ = loadGlApi([](const char* name) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); });
}

GlfwWindowContext::~GlfwWindowContext() {
  glfwDestroyWindow(window_);
  glfwTerminate();
}

void GlfwWindowContext::makeCurrent() { glfwMakeContextCurrent(window_); }

int GlfwWindowContext::width() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return w;
}

int GlfwWindowContext::height() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return h;
}

void GlfwWindowContext::swapBuffers() { glfwSwapBuffers(window_); }

}  // namespace parting
