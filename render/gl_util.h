// Small GL helpers shared by the scene and figure renderers: shader programs and an offscreen,
// multisampled render target with a resolve step.
#pragma once

#include <string>

#include "render/gl_context.h"
#include "render/image.h"

namespace phd::render {

// Compiles and links a program; throws std::runtime_error with the GL log on failure.
GLuint make_program(const GlApi& gl, const char* vertex_src, const char* fragment_src);

// A multisampled colour + depth framebuffer of a fixed size, resolved (blit) into a single-sample
// framebuffer for reading, or into any target framebuffer (0: a window's default framebuffer).
class RenderTarget {
 public:
  RenderTarget(const GlApi& gl, int width, int height, int samples);
  ~RenderTarget();
  RenderTarget(const RenderTarget&) = delete;
  RenderTarget& operator=(const RenderTarget&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  int samples() const { return samples_; }
  void bind();                         // binds the multisampled framebuffer and sets the viewport
  void resolve_to(GLuint target_fbo);  // blits the colour into target_fbo (same size)
  // Resolves and reads the pixels, top row first. out is resized if needed.
  void read(Image& out);

 private:
  const GlApi& gl_;
  int width_, height_, samples_;
  GLuint fbo_ = 0, color_ = 0, depth_ = 0;
  GLuint resolve_fbo_ = 0, resolve_color_ = 0;
};

}  // namespace phd::render
