#include "render/gl_objects.h"

#include "render/shader_sources.h"

#include <stdexcept>
#include <vector>

namespace parting {
namespace {

GLuint genBuffer(const GlApi& gl) {
  GLuint id = 0;
  gl.GenBuffers(1, &id);
  return id;
}
GLuint genVertexArray(const GlApi& gl) {
  GLuint id = 0;
  gl.GenVertexArrays(1, &id);
  return id;
}
GLuint genTexture(const GlApi& gl) {
  GLuint id = 0;
  gl.GenTextures(1, &id);
  return id;
}
GLuint genFramebuffer(const GlApi& gl) {
  GLuint id = 0;
  gl.GenFramebuffers(1, &id);
  return id;
}

GLuint compileShader(const GlApi& gl, GLenum type, const std::string& name) {
  const GLuint shader = gl.CreateShader(type);
  // Every stage gets the version line and the shared functions of common.glsl.
  const char* sources[3] = {"#version 330 core\n", shaderSource("common.glsl"), shaderSource(name)};
  gl.ShaderSource(shader, 3, sources, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    gl.GetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<size_t>(length) + 1, '\0');
    gl.GetShaderInfoLog(shader, length, nullptr, log.data());
    gl.DeleteShader(shader);
    throw std::runtime_error("shader " + name + ": " + std::string(log.data()));
  }
  return shader;
}

}  // namespace

const char* shaderSource(const std::string& name) {
  for (const EmbeddedShader& s : embeddedShaders()) {
    if (name == s.name) return s.source;
  }
  throw std::runtime_error("shader " + name + " is not embedded (shaders/*.glsl)");
}

GlBuffer::GlBuffer(const GlApi& gl) : GlObject(gl, genBuffer(gl)) {}
GlBuffer::~GlBuffer() {
  if (id_) gl_->DeleteBuffers(1, &id_);
}
void GlBuffer::upload(GLenum target, const void* data, size_t bytes, GLenum usage) {
  gl_->BindBuffer(target, id_);
  if (bytes > bytes_ || bytes_ == 0) {
    gl_->BufferData(target, static_cast<GLsizeiptr>(bytes), data, usage);
    bytes_ = bytes;
  } else if (bytes > 0) {
    gl_->BufferSubData(target, 0, static_cast<GLsizeiptr>(bytes), data);
  }
}

GlVertexArray::GlVertexArray(const GlApi& gl) : GlObject(gl, genVertexArray(gl)) {}
GlVertexArray::~GlVertexArray() {
  if (id_) gl_->DeleteVertexArrays(1, &id_);
}
void GlVertexArray::bind() const { gl_->BindVertexArray(id_); }
void GlVertexArray::floatAttribute(GLuint location, const GlBuffer& buffer, int components) const {
  bind();
  gl_->BindBuffer(GL_ARRAY_BUFFER, buffer.id());
  gl_->EnableVertexAttribArray(location);
  gl_->VertexAttribPointer(location, components, GL_FLOAT, GL_FALSE, 0, nullptr);
}
void GlVertexArray::interleavedAttribute(GLuint location, const GlBuffer& buffer, int components, GLenum type,
                                         bool normalized, int stride, size_t offset) const {
  bind();
  gl_->BindBuffer(GL_ARRAY_BUFFER, buffer.id());
  gl_->EnableVertexAttribArray(location);
  gl_->VertexAttribPointer(location, components, type, normalized ? GL_TRUE : GL_FALSE, stride,
                           reinterpret_cast<const void*>(offset));
}
void GlVertexArray::intAttribute(GLuint location, const GlBuffer& buffer, int components, GLenum type) const {
  bind();
  gl_->BindBuffer(GL_ARRAY_BUFFER, buffer.id());
  gl_->EnableVertexAttribArray(location);
  gl_->VertexAttribIPointer(location, components, type, 0, nullptr);
}

GlBufferTexture::GlBufferTexture(const GlApi& gl, GLenum internalFormat)
    : GlObject(gl, genTexture(gl)), buffer_(gl), format_(internalFormat) {}
GlBufferTexture::~GlBufferTexture() {
  if (id_) gl_->DeleteTextures(1, &id_);
}
void GlBufferTexture::upload(const void* data, size_t bytes) {
  // An empty TBO is not valid storage; keep at least one texel.
  static const float zeros[4] = {0, 0, 0, 0};
  if (bytes == 0) {
    data = zeros;
    bytes = sizeof zeros;
  }
  buffer_.upload(GL_TEXTURE_BUFFER, data, bytes, GL_DYNAMIC_DRAW);
  gl_->BindTexture(GL_TEXTURE_BUFFER, id_);
  gl_->TexBuffer(GL_TEXTURE_BUFFER, format_, buffer_.id());
}
void GlBufferTexture::bind(int unit) const {
  gl_->ActiveTexture(GL_TEXTURE0 + unit);
  gl_->BindTexture(GL_TEXTURE_BUFFER, id_);
}

GlTexture2D::GlTexture2D(const GlApi& gl) : GlObject(gl, genTexture(gl)) {}
GlTexture2D::~GlTexture2D() {
  if (id_) gl_->DeleteTextures(1, &id_);
}
void GlTexture2D::uploadRgba(int width, int height, const unsigned char* pixels) {
  gl_->BindTexture(GL_TEXTURE_2D, id_);
  gl_->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl_->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl_->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl_->TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, pixels);
}
void GlTexture2D::bind(int unit) const {
  gl_->ActiveTexture(GL_TEXTURE0 + unit);
  gl_->BindTexture(GL_TEXTURE_2D, id_);
}

GlProgram::GlProgram(const GlApi& gl, const std::string& vertex, const std::string& geometry,
                     const std::string& fragment)
    : GlObject(gl, gl.CreateProgram()) {
  std::vector<GLuint> shaders;
  try {
    shaders.push_back(compileShader(gl, GL_VERTEX_SHADER, vertex));
    if (!geometry.empty()) shaders.push_back(compileShader(gl, GL_GEOMETRY_SHADER, geometry));
    shaders.push_back(compileShader(gl, GL_FRAGMENT_SHADER, fragment));
  } catch (...) {
    for (GLuint s : shaders) gl.DeleteShader(s);
    gl.DeleteProgram(id_);
    throw;
  }
  for (GLuint s : shaders) gl.AttachShader(id_, s);
  gl.LinkProgram(id_);
  for (GLuint s : shaders) gl.DeleteShader(s);
  GLint ok = 0;
  gl.GetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    gl.GetProgramiv(id_, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<size_t>(length) + 1, '\0');
    gl.GetProgramInfoLog(id_, length, nullptr, log.data());
    gl.DeleteProgram(id_);
    throw std::runtime_error("program " + vertex + "+" + fragment + ": " + std::string(log.data()));
  }
}
GlProgram::~GlProgram() {
  if (id_) gl_->DeleteProgram(id_);
}
void GlProgram::use() const { gl_->UseProgram(id_); }
GLint GlProgram::location(const char* name) const { return gl_->GetUniformLocation(id_, name); }
void GlProgram::set(const char* name, int v) const { gl_->Uniform1i(location(name), v); }
void GlProgram::set(const char* name, float v) const { gl_->Uniform1f(location(name), v); }
void GlProgram::set(const char* name, const Eigen::Vector2f& v) const { gl_->Uniform2f(location(name), v.x(), v.y()); }
void GlProgram::set(const char* name, const Eigen::Vector3f& v) const {
  gl_->Uniform3f(location(name), v.x(), v.y(), v.z());
}
void GlProgram::set(const char* name, const Eigen::Vector4f& v) const {
  gl_->Uniform4f(location(name), v.x(), v.y(), v.z(), v.w());
}
void GlProgram::set(const char* name, const Eigen::Matrix4f& m) const {
  gl_->UniformMatrix4fv(location(name), 1, GL_FALSE, m.data());  // Eigen is column-major like GL
}

GlFramebuffer::GlFramebuffer(const GlApi& gl, int width, int height)
    : GlObject(gl, genFramebuffer(gl)), width_(width), height_(height) {
  gl.GenRenderbuffers(1, &color_);
  gl.GenRenderbuffers(1, &depth_);
  gl.BindRenderbuffer(GL_RENDERBUFFER, color_);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  gl.BindRenderbuffer(GL_RENDERBUFFER, depth_);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  gl.BindFramebuffer(GL_FRAMEBUFFER, id_);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("OpenGL: offscreen framebuffer incomplete");
  }
}
GlFramebuffer::GlFramebuffer(GlFramebuffer&& o) noexcept
    : GlObject(std::move(o)), color_(o.color_), depth_(o.depth_), width_(o.width_), height_(o.height_) {
  o.color_ = o.depth_ = 0;
}
GlFramebuffer::~GlFramebuffer() {
  if (color_) gl_->DeleteRenderbuffers(1, &color_);
  if (depth_) gl_->DeleteRenderbuffers(1, &depth_);
  if (id_) gl_->DeleteFramebuffers(1, &id_);
}
void GlFramebuffer::bind() const { gl_->BindFramebuffer(GL_FRAMEBUFFER, id_); }

}  // namespace parting
