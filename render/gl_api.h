// The OpenGL 3.3 core entry points parting uses, as a table of function
// pointers filled through the context provider's getProcAddress
// (glfwGetProcAddress for a window, OSMesaGetProcAddress headless).
//
// Why a table instead of linking libGL: in a process that renders through
// OSMesa, libGL's exported symbols dispatch to GLX's (absent) context, so
// direct calls silently do nothing. A table loaded from the provider always
// reaches the context that was made current. It is passed explicitly (no
// global), like the context it belongs to.
#pragma once

#include <GL/glcorearb.h>

#include <functional>

namespace parting {

// X(type, Name) for each function glName.
#define PARTING_GL_FUNCTIONS(X)                                     \
  X(PFNGLGETERRORPROC, GetError)                                    \
  X(PFNGLGETSTRINGPROC, GetString)                                  \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                              \
  X(PFNGLENABLEPROC, Enable)                                        \
  X(PFNGLDISABLEPROC, Disable)                                      \
  X(PFNGLISENABLEDPROC, IsEnabled)                                  \
  X(PFNGLVIEWPORTPROC, Viewport)                                    \
  X(PFNGLSCISSORPROC, Scissor)                                      \
  X(PFNGLCLEARPROC, Clear)                                          \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                  \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                  \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                                  \
  X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)                  \
  X(PFNGLBLENDEQUATIONPROC, BlendEquation)                          \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                          \
  X(PFNGLLINEWIDTHPROC, LineWidth)                                  \
  X(PFNGLFINISHPROC, Finish)                                        \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                              \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                            \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                          \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                \
  X(PFNGLBUFFERDATAPROC, BufferData)                                \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                          \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                      \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                      \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)      \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)              \
  X(PFNGLVERTEXATTRIBIPOINTERPROC, VertexAttribIPointer)            \
  X(PFNGLCREATESHADERPROC, CreateShader)                            \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                            \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                          \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                              \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                    \
  X(PFNGLDELETESHADERPROC, DeleteShader)                            \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                          \
  X(PFNGLATTACHSHADERPROC, AttachShader)                            \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                              \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                            \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                  \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                          \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                  \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                  \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                                  \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                                  \
  X(PFNGLUNIFORM4FPROC, Uniform4f)                                  \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                    \
  X(PFNGLGENTEXTURESPROC, GenTextures)                              \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                        \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                              \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                          \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                          \
  X(PFNGLTEXBUFFERPROC, TexBuffer)                                  \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                      \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                      \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)      \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                    \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)              \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                    \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)              \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)        \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)

/// Function table of one GL context. Call as `gl.Clear(GL_COLOR_BUFFER_BIT)`.
struct GlApi {
#define PARTING_GL_MEMBER(type, name) type name = nullptr;
  PARTING_GL_FUNCTIONS(PARTING_GL_MEMBER)
#undef PARTING_GL_MEMBER
};

/// Resolves "glName" to an entry point of the current context (nullptr if absent).
using GlProcLoader = std::function<void*(const char* name)>;

/// Fills the table from `loader` with a context current. Throws
/// std::runtime_error naming the first missing function, and if the context
/// reports a version below 3.3.
GlApi loadGlApi(const GlProcLoader& loader);

/// Throws std::runtime_error("<where>: GL error 0x...") if glGetError reports one.
void checkGlError(const GlApi& gl, const char* where);

}  // namespace parting
