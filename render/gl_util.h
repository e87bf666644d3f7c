// SPDX-License-Identifier: BSD-3-Clause
// Small GL helpers of the scene renderer: shader programs and an offscreen,
// multisampled render target with a resolve step into a single-sample colour texture.
#pragma once

#include <string>

#include "render/gl_context.h"
#include "render/image.h"

namespace phd::render {

// Compiles and links a program; throws std::runtime_error with the GL log on failure.
GLuint make_program(const GlApi& gl, const char* vertex_src, const char* fragment_src);

// True when the context has the extension (e.g. "GL_MESA_pack_invert").
bool has_gl_extension(const GlApi& gl, const char* name);

// Reads the colour of framebuffer `fbo` (width x height) into out (resized if needed), top row first:
// GL keeps rows bottom to top, so they are flipped, by ReadPixels itself when pack_invert (the context
// has GL_MESA_pack_invert, as Mesa's do), else by a copy.
void read_framebuffer(const GlApi& gl, GLuint fbo, int width, int height, bool pack_invert, Image& out);

// A colour + depth framebuffer of a fixed size. With samples > 1 it is multisampled and resolved (blit)
// into a single-sample colour texture; with 1 sample the scene is drawn straight into that texture (no
// copy). The resolved colour can be read back, sampled by a post-process pass (color_texture()), or
// blitted into any target framebuffer (0: a window's default framebuffer).
class RenderTarget {
 public:
  RenderTarget(const GlApi& gl, int width, int height, int samples);
  ~RenderTarget();
  RenderTarget(const RenderTarget&) = delete;
  RenderTarget& operator=(const RenderTarget&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  int samples() const { return samples_; }
  void bind();                         // binds the framebuffer to draw into and sets the viewport
  GLuint framebuffer() const { return fbo_; }  // the one drawn into (multisampled when samples > 1)
  void resolve();                      // multisampled colour -> colour texture (nothing at 1 sample)
  GLuint color_texture() const { return resolve_color_; }  // valid after resolve()
  GLuint resolved_framebuffer() const { return resolve_fbo_; }  // holds color_texture()
  void resolve_to(GLuint target_fbo);  // blits the colour into target_fbo (same size)
  // Resolves and reads the pixels, top row first. out is resized if needed.
  void read(Image& out);

 private:
  const GlApi& gl_;
  int width_, height_, samples_;
  bool pack_invert_ = false;
  GLuint fbo_ = 0, color_ = 0, depth_ = 0;
  GLuint resolve_fbo_ = 0, resolve_color_ = 0;
};

}  // namespace phd::render
