// SPDX-License-Identifier: BSD-3-Clause
#include "render/text_overlay.h"

#include <algorithm>
#include <cmath>

namespace phd::render {

double draw_text(Image& image, Font& font, const std::string& text, double x, double y, int size_px,
                 const Eigen::Vector4d& rgba) {
  double pen = 0.0;
  const int oy = static_cast<int>(std::lround(y));
  for (char32_t c : decode_utf8(text)) {
    const Glyph& g = font.glyph(c, size_px);
    const int ox = static_cast<int>(std::lround(x + pen)) + g.left;
    for (int gy = 0; gy < g.height; ++gy) {
      const int py = oy - g.top + gy;
      if (py < 0 || py >= image.height) continue;
      for (int gx = 0; gx < g.width; ++gx) {
        const int px = ox + gx;
        if (px < 0 || px >= image.width) continue;
        const double a = rgba[3] * g.bitmap[gy * g.width + gx] / 255.0;
        if (a <= 0.0) continue;
        std::uint8_t* p = image.pixel(px, py);
        for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(std::lround(p[k] * (1.0 - a) + 255.0 * rgba[k] * a));
      }
    }
    pen += g.advance_px;
  }
  return pen;
}

}  // namespace phd::render
