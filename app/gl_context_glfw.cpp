// GLFW provider: a window with a 3.3 core context (works under xvfb-run).
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "app/gl_context.h"

#include <cstdio>
#include <stdexcept>
#include <string>

namespace parting {

namespace {

/// GLFW's description of its last error on this thread ("" if none).
std::string lastGlfwError() {
  const char* text = nullptr;
  glfwGetError(&text);
  return text ? text : "";
}

}  // namespace

GlfwWindowContext::GlfwWindowContext(int width, int height, const std::string& title) {
  // No callback until the window exists: a missing display must give the
  // caller's one-line message, not GLFW's own line on stderr as well.
  glfwSetErrorCallback(nullptr);
  if (!glfwInit()) throw NoDisplayError("no display available: " + lastGlfwError());
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    const std::string why = lastGlfwError();
    glfwTerminate();
    throw std::runtime_error("cannot create a window with an OpenGL 3.3 core context: " + why);
  }
  glfwSetErrorCallback([](int code, const char* text) { std::fprintf(stderr, "GLFW error %d: %s\n", code, text); });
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
