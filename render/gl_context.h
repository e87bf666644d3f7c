// SPDX-License-Identifier: BSD-3-Clause
// An OpenGL 3.3+ core context and the GL functions the renderer uses, loaded through the context.
//
// The renderer never knows what it draws into: it gets a GlContext (OSMesa for headless runs; a window
// context such as GLFW's later) and draws into framebuffer objects it owns, or into a target framebuffer
// it is given (0 for a window's default framebuffer). GL function pointers come from the context's
// proc_address(), so the same code runs on OSMesa (OSMesaGetProcAddress) and on a window (glfwGetProcAddress).
#pragma once

#include <GL/glcorearb.h>

#include <memory>
#include <string>

namespace phd::render {

// GL 1.1 function types, declared here because glcorearb.h skips them when <GL/gl.h> came first.
using PhdGlPolygonOffset = void(APIENTRYP)(GLfloat, GLfloat);
using PhdGlDrawArrays = void(APIENTRYP)(GLenum, GLint, GLsizei);
using PhdGlDrawElements = void(APIENTRYP)(GLenum, GLsizei, GLenum, const void*);
using PhdGlGenTextures = void(APIENTRYP)(GLsizei, GLuint*);
using PhdGlDeleteTextures = void(APIENTRYP)(GLsizei, const GLuint*);
using PhdGlBindTexture = void(APIENTRYP)(GLenum, GLuint);
using PhdGlTexSubImage2D = void(APIENTRYP)(GLenum, GLint, GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, const void*);

// The GL 3.3 core functions used by phd_render. X(type, name) lists them once.
#define PHD_GL_FUNCTIONS(X)                                                                                      \
  X(PFNGLGETSTRINGPROC, GetString) X(PFNGLGETSTRINGIPROC, GetStringi) X(PFNGLGETINTEGERVPROC, GetIntegerv) X(PFNGLGETERRORPROC, GetError)           \
  X(PFNGLENABLEPROC, Enable) X(PFNGLDISABLEPROC, Disable) X(PFNGLVIEWPORTPROC, Viewport)                         \
  X(PFNGLSCISSORPROC, Scissor) X(PFNGLCLEARCOLORPROC, ClearColor) X(PFNGLCLEARPROC, Clear)                       \
  X(PFNGLCLEARDEPTHPROC, ClearDepth) X(PFNGLDEPTHFUNCPROC, DepthFunc) X(PFNGLDEPTHMASKPROC, DepthMask)            \
  X(PFNGLBLENDFUNCPROC, BlendFunc) X(PFNGLCULLFACEPROC, CullFace) X(PFNGLFRONTFACEPROC, FrontFace) X(PhdGlPolygonOffset, PolygonOffset)       \
  X(PFNGLPIXELSTOREIPROC, PixelStorei) X(PFNGLREADPIXELSPROC, ReadPixels) X(PFNGLFINISHPROC, Finish)             \
  X(PFNGLREADBUFFERPROC, ReadBuffer) X(PFNGLDRAWBUFFERPROC, DrawBuffer)                                          \
  X(PFNGLGENBUFFERSPROC, GenBuffers) X(PFNGLDELETEBUFFERSPROC, DeleteBuffers) X(PFNGLBINDBUFFERPROC, BindBuffer)  \
  X(PFNGLBUFFERDATAPROC, BufferData) X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                    \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays) X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray) X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)       \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer) X(PhdGlDrawArrays, DrawArrays)                        \
  X(PhdGlDrawElements, DrawElements)                                                                         \
  X(PFNGLCREATESHADERPROC, CreateShader) X(PFNGLSHADERSOURCEPROC, ShaderSource)                                  \
  X(PFNGLCOMPILESHADERPROC, CompileShader) X(PFNGLGETSHADERIVPROC, GetShaderiv)                                  \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog) X(PFNGLDELETESHADERPROC, DeleteShader)                          \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram) X(PFNGLATTACHSHADERPROC, AttachShader)                                \
  X(PFNGLLINKPROGRAMPROC, LinkProgram) X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                    \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog) X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                      \
  X(PFNGLUSEPROGRAMPROC, UseProgram) X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                          \
  X(PFNGLBINDATTRIBLOCATIONPROC, BindAttribLocation)                                                             \
  X(PFNGLUNIFORM1IPROC, Uniform1i) X(PFNGLUNIFORM1FPROC, Uniform1f) X(PFNGLUNIFORM2FPROC, Uniform2f)              \
  X(PFNGLUNIFORM3FPROC, Uniform3f) X(PFNGLUNIFORM4FPROC, Uniform4f)                                              \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv) X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                  \
  X(PhdGlGenTextures, GenTextures) X(PhdGlDeleteTextures, DeleteTextures)                                \
  X(PhdGlBindTexture, BindTexture) X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                  \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D) X(PhdGlTexSubImage2D, TexSubImage2D)                                    \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri) X(PFNGLTEXPARAMETERFVPROC, TexParameterfv)                            \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers) X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer) X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)            \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                                                   \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus) X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)        \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers) X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)            \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                                                                 \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)                                     \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)

struct GlApi {
#define PHD_GL_MEMBER(type, name) type name = nullptr;
  PHD_GL_FUNCTIONS(PHD_GL_MEMBER)
#undef PHD_GL_MEMBER
};

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Makes the context current on the calling thread.
  virtual void make_current() = 0;
  // The address of a GL function, or null.
  virtual void* proc_address(const char* name) = 0;
  // "OSMesa: llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6".
  std::string description();
  // The loaded functions (loaded on first use; the context must be current). Throws std::runtime_error
  // naming the first missing function.
  const GlApi& gl();

 protected:
  virtual std::string kind() const = 0;

 private:
  std::unique_ptr<GlApi> api_;
};

// A headless OpenGL >= 3.3 core context through OSMesa (Mesa's llvmpipe on this machine), made current.
// The renderer draws into its own framebuffer objects; OSMesa's own buffer is a small placeholder.
// Throws std::runtime_error when OSMesa cannot give a 3.3 core context, MissingLibraryError
// (render/dynamic_library.h) when libOSMesa cannot be loaded (the first context of a process loads it).
std::unique_ptr<GlContext> create_osmesa_context();

}  // namespace phd::render
