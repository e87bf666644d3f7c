// SPDX-License-Identifier: BSD-3-Clause
// Text drawn straight onto an Image on the CPU (glyph coverage alpha-blended), for captions over
// rendered frames (time stamp, case names) without another GL pass.
#pragma once

#include <Eigen/Core>
#include <string>

#include "render/font.h"
#include "render/image.h"

namespace phd::render {

// Draws UTF-8 text with its baseline starting at (x, y) [px, y down]; returns the advance width [px].
double draw_text(Image& image, Font& font, const std::string& text, double x, double y, int size_px,
                 const Eigen::Vector4d& rgba);

}  // namespace phd::render
