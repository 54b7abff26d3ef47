#include "render/gl_api.h"

#include <cstdio>
#include <stdexcept>
#include <string>

namespace parting {

GlApi loadGlApi(const GlProcLoader& loader) {
  GlApi gl;
#define PARTING_GL_LOAD(type, name)                                             \
  gl.name = reinterpret_cast<type>(loader("gl" #name));                         \
  if (!gl.name) throw std::runtime_error("OpenGL: missing entry point gl" #name);
  PARTING_GL_FUNCTIONS(PARTING_GL_LOAD)
#undef PARTING_GL_LOAD
  GLint major = 0, minor = 0;
  gl.GetIntegerv(GL_MAJOR_VERSION, &major);
  gl.GetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < 33) {
    throw std::runtime_error("OpenGL: need version 3.3 core, context has " + std::to_string(major) + "." +
                             std::to_string(minor));
  }
  return gl;
}

void checkGlError(const GlApi& gl, const char* where) {
  const GLenum error = gl.GetError();
  if (error == GL_NO_ERROR) return;
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", error);
  throw std::runtime_error(std::string(where) + ": GL error " + code);
}

}  // namespace parting
