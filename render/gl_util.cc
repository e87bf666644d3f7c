// SPDX-License-Identifier: BSD-3-Clause
#include "render/gl_util.h"

#include <cstring>
#include <stdexcept>
#include <vector>

namespace phd::render {
namespace {

GLuint compile(const GlApi& gl, GLenum type, const char* src) {
  const GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, 1, &src, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
    gl.DeleteShader(s);
    throw std::runtime_error(std::string("GL shader compilation failed: ") + log);
  }
  return s;
}

}  // namespace

GLuint make_program(const GlApi& gl, const char* vertex_src, const char* fragment_src) {
  const GLuint vs = compile(gl, GL_VERTEX_SHADER, vertex_src);
  const GLuint fs = compile(gl, GL_FRAGMENT_SHADER, fragment_src);
  const GLuint p = gl.CreateProgram();
  gl.AttachShader(p, vs);
  gl.AttachShader(p, fs);
  gl.LinkProgram(p);
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  GLint ok = 0;
  gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
    gl.DeleteProgram(p);
    throw std::runtime_error(std::string("GL program link failed: ") + log);
  }
  return p;
}

RenderTarget::RenderTarget(const GlApi& gl, int width, int height, int samples)
    : gl_(gl), width_(width), height_(height), samples_(samples) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("RenderTarget: size must be positive");
  GLint max_samples = 1;
  gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  if (samples_ > max_samples) samples_ = max_samples;
  if (samples_ < 1) samples_ = 1;
  pack_invert_ = has_gl_extension(gl, "GL_MESA_pack_invert");
  // Single-sample colour texture: the resolve destination, or the drawing surface at 1 sample.
  gl.GenFramebuffers(1, &resolve_fbo_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
  gl.GenTextures(1, &resolve_color_);
  gl.BindTexture(GL_TEXTURE_2D, resolve_color_);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl.BindTexture(GL_TEXTURE_2D, 0);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, resolve_color_, 0);
  if (samples_ == 1) {
    gl.GenRenderbuffers(1, &depth_);
    gl.BindRenderbuffer(GL_RENDERBUFFER, depth_);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  }
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("GL: resolve framebuffer incomplete");
  }
  if (samples_ == 1) {
    fbo_ = resolve_fbo_;
  } else {
    gl.GenFramebuffers(1, &fbo_);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl.GenRenderbuffers(1, &color_);
    gl.BindRenderbuffer(GL_RENDERBUFFER, color_);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, width, height);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
    gl.GenRenderbuffers(1, &depth_);
    gl.BindRenderbuffer(GL_RENDERBUFFER, depth_);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_DEPTH_COMPONENT24, width, height);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("GL: multisampled framebuffer incomplete");
    }
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
}

RenderTarget::~RenderTarget() {
  if (fbo_ != resolve_fbo_) gl_.DeleteFramebuffers(1, &fbo_);
  gl_.DeleteFramebuffers(1, &resolve_fbo_);
  if (color_) gl_.DeleteRenderbuffers(1, &color_);
  gl_.DeleteRenderbuffers(1, &depth_);
  gl_.DeleteTextures(1, &resolve_color_);
}

void RenderTarget::bind() {
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl_.Viewport(0, 0, width_, height_);
}

void RenderTarget::resolve() {
  if (fbo_ == resolve_fbo_) return;
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
  gl_.BlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
}

void RenderTarget::resolve_to(GLuint target_fbo) {
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, target_fbo);
  gl_.BlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
}

bool has_gl_extension(const GlApi& gl, const char* name) {
  GLint n = 0;
  gl.GetIntegerv(GL_NUM_EXTENSIONS, &n);
  for (GLint i = 0; i < n; ++i) {
    const GLubyte* e = gl.GetStringi(GL_EXTENSIONS, static_cast<GLuint>(i));
    if (e && std::strcmp(reinterpret_cast<const char*>(e), name) == 0) return true;
  }
  return false;
}

void read_framebuffer(const GlApi& gl, GLuint fbo, int width, int height, bool pack_invert, Image& out) {
  constexpr GLenum kPackInvertMesa = 0x8758;  // GL_MESA_pack_invert
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  if (out.width != width || out.height != height) out = Image(width, height);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  if (pack_invert) gl.PixelStorei(kPackInvertMesa, GL_TRUE);
  gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, out.rgba.data());
  if (pack_invert) gl.PixelStorei(kPackInvertMesa, GL_FALSE);
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  if (pack_invert) return;
  // GL rows go bottom to top; Image rows top to bottom.
  const size_t row = static_cast<size_t>(width) * 4;
  std::vector<std::uint8_t> tmp(row);
  for (int y = 0; y < height / 2; ++y) {
    std::uint8_t* a = out.rgba.data() + y * row;
    std::uint8_t* b = out.rgba.data() + (height - 1 - y) * row;
    std::memcpy(tmp.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, tmp.data(), row);
  }
}

void RenderTarget::read(Image& out) {
  resolve();
  read_framebuffer(gl_, resolve_fbo_, width_, height_, pack_invert_, out);
}

}  // namespace phd::render
