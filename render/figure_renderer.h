// SPDX-License-Identifier: BSD-3-Clause
// Draws a laid-out figure (Drawing) with OpenGL 3.3 core into the same kind of context as the scene,
// so a GUI can show the very figures that are written to PNG. Lines become quads of their width (dashes
// split on the CPU), text is drawn from a glyph atlas (FreeType bitmaps in an R8 texture), everything
// anti-aliased through the multisampled target; clipping to the plot box through the scissor test.
#pragma once

#include <memory>

#include "render/figure.h"
#include "render/font.h"
#include "render/gl_context.h"
#include "render/image.h"

namespace phd::render {

class FigureRenderer {
 public:
  FigureRenderer(GlContext& ctx, Font& font, int msaa_samples = 4);
  ~FigureRenderer();
  FigureRenderer(const FigureRenderer&) = delete;
  FigureRenderer& operator=(const FigureRenderer&) = delete;

  // Draws into target_fbo (the drawing's size), e.g. 0 for a window.
  void draw(const Drawing& drawing, unsigned target_fbo);
  Image render(const Drawing& drawing);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Lays out, renders and writes "<stem>.png" and "<stem>.svg". Throws phd::InputError if not writable.
void write_figure(FigureRenderer& renderer, Font& font, const Figure& figure, const std::string& stem);

}  // namespace phd::render
