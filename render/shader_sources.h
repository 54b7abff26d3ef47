// Shader sources embedded at build time (render/embed_shaders.cmake turns
// shaders/*.glsl into the generated shader_sources.cpp).
#pragma once

#include <string>
#include <vector>

namespace parting {

struct EmbeddedShader {
  const char* name;    ///< file name in shaders/, e.g. "mesh.vert.glsl"
  const char* source;  ///< the file's text
};

/// Every embedded shader, sorted by name.
const std::vector<EmbeddedShader>& embeddedShaders();
/// The source of shaders/<name>; throws std::runtime_error if it was not embedded.
const char* shaderSource(const std::string& name);

}  // namespace parting
