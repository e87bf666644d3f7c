// SPDX-License-Identifier: BSD-3-Clause
// Draws a laid-out figure (Drawing) into an Image on the CPU, without any GL context.
//
// Geometry: every rectangle fill is one quad; rectangle strokes and polylines become quads of their
// width (square caps of half the width on solid lines so joints have no gaps; dashes and dots split
// along the polyline, their on/off state carried across points, without caps). Quads are covered with
// 16 samples per pixel (one sample in each row and column of a 16 x 16 sub-grid), and the samples an
// item covers are merged before it is blended, so the overlapping quads of one line count once.
// Items are blended source-over in drawing order onto the opaque background, sample by sample where
// a pixel is partly covered (as in a multisampled target: a line drawn over another in the same place
// hides it, edges included), then each pixel is the mean of its samples. Lines are clipped to their
// clip box widened to whole pixels (floor of its minimum, ceiling of its maximum). Text is blended from
// the font's glyph bitmaps at integer pixel positions; vertical text reads upwards.
// The result is opaque and the same bytes on every run.
#pragma once

#include <string>

#include "render/figure.h"
#include "render/font.h"
#include "render/image.h"

namespace phd::render {

// The drawing at its size (drawing.width_px x drawing.height_px), alpha 255 everywhere.
Image rasterize_drawing(const Drawing& drawing, Font& font);

// Lays out, rasterises and writes "<stem>.png" and "<stem>.svg". Throws phd::InputError if not writable.
void write_figure(Font& font, const Figure& figure, const std::string& stem);

}  // namespace phd::render
