// RAII owners for every GL object the renderer creates: each is move-only and
// deletes its object in the destructor, so no GL name leaks on an exception
// or a scene change. All take the context's function table (render/gl_api.h)
// and must be destroyed while that context is current.
#pragma once

#include "render/gl_api.h"

#include <Eigen/Core>

#include <cstddef>
#include <string>

namespace parting {

/// Base of the owners: the table and one GL name; move transfers ownership.
class GlObject {
 public:
  GlObject(const GlObject&) = delete;
  GlObject& operator=(const GlObject&) = delete;
  GLuint id() const { return id_; }

 protected:
  GlObject(const GlApi& gl, GLuint id) : gl_(&gl), id_(id) {}
  GlObject(GlObject&& o) noexcept : gl_(o.gl_), id_(o.id_) { o.id_ = 0; }
  const GlApi* gl_;
  GLuint id_;
};

/// A buffer object (vertex, index or texture-buffer storage).
class GlBuffer : public GlObject {
 public:
  explicit GlBuffer(const GlApi& gl);
  GlBuffer(GlBuffer&& o) noexcept : GlObject(std::move(o)), bytes_(o.bytes_) {}
  ~GlBuffer();
  /// Replaces the contents (reallocates only when the size grows).
  void upload(GLenum target, const void* data, size_t bytes, GLenum usage = GL_STATIC_DRAW);
  size_t bytes() const { return bytes_; }

 private:
  size_t bytes_ = 0;
};

class GlVertexArray : public GlObject {
 public:
  explicit GlVertexArray(const GlApi& gl);
  GlVertexArray(GlVertexArray&& o) noexcept : GlObject(std::move(o)) {}
  ~GlVertexArray();
  void bind() const;
  /// Binds `buffer` as GL_ARRAY_BUFFER and sets float attribute `location` (tightly packed, `components` wide).
  void floatAttribute(GLuint location, const GlBuffer& buffer, int components) const;
  /// Interleaved float (or normalized integer) attribute at `offset` bytes with `stride`.
  void interleavedAttribute(GLuint location, const GlBuffer& buffer, int components, GLenum type, bool normalized,
                            int stride, size_t offset) const;
  /// Same for an integer attribute (read as uint/int in the shader, not converted).
  void intAttribute(GLuint location, const GlBuffer& buffer, int components, GLenum type) const;
};

/// A buffer texture (GL 3.1 TBO): per-face or per-part data the shaders read
/// with texelFetch, so per-face colours change without touching the vertices.
class GlBufferTexture : public GlObject {
 public:
  GlBufferTexture(const GlApi& gl, GLenum internalFormat);
  GlBufferTexture(GlBufferTexture&& o) noexcept
      : GlObject(std::move(o)), buffer_(std::move(o.buffer_)), format_(o.format_) {}
  ~GlBufferTexture();
  void upload(const void* data, size_t bytes);
  /// Binds to texture unit `unit`.
  void bind(int unit) const;

 private:
  GlBuffer buffer_;
  GLenum format_;
};

/// A 2D RGBA8 texture (ImGui's font atlas).
class GlTexture2D : public GlObject {
 public:
  explicit GlTexture2D(const GlApi& gl);
  GlTexture2D(GlTexture2D&& o) noexcept : GlObject(std::move(o)) {}
  ~GlTexture2D();
  void uploadRgba(int width, int height, const unsigned char* pixels);
  void bind(int unit) const;
};

/// A linked program from embedded shader files (render/shader_sources.h).
/// Compile and link errors throw std::runtime_error with the shader log.
class GlProgram : public GlObject {
 public:
  /// `geometry` may be empty.
  GlProgram(const GlApi& gl, const std::string& vertex, const std::string& geometry, const std::string& fragment);
  GlProgram(GlProgram&& o) noexcept : GlObject(std::move(o)) {}
  ~GlProgram();
  void use() const;
  GLint location(const char* name) const;
  void set(const char* name, int v) const;
  void set(const char* name, float v) const;
  void set(const char* name, const Eigen::Vector2f& v) const;
  void set(const char* name, const Eigen::Vector3f& v) const;
  void set(const char* name, const Eigen::Vector4f& v) const;
  void set(const char* name, const Eigen::Matrix4f& m) const;
};

/// An offscreen framebuffer with RGBA8 colour and 24-bit depth renderbuffers.
class GlFramebuffer : public GlObject {
 public:
  GlFramebuffer(const GlApi& gl, int width, int height);
  GlFramebuffer(GlFramebuffer&& o) noexcept;
  ~GlFramebuffer();
  void bind() const;
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  GLuint color_ = 0, depth_ = 0;
  int width_, height_;
};

}  // namespace parting
