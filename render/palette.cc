// SPDX-License-Identifier: BSD-3-Clause
#include "render/palette.h"

#include <algorithm>
#include <iterator>

namespace phd::render {

std::vector<std::size_t> controller_hues(const std::vector<LawHue>& laws) {
  std::vector<std::size_t> hues;
  std::vector<bool> taken(kHues, false);
  for (LawHue law : laws) {
    std::size_t h = static_cast<std::size_t>(law);
    if (law == LawHue::kOther || taken[h]) {
      h = kHues;  // none free: reuse, in order
      for (std::size_t k = 0; k < kHues; ++k) {
        const std::size_t c = (static_cast<std::size_t>(LawHue::kOther) + k) % kHues;
        if (!taken[c]) {
          h = c;
          break;
        }
      }
      if (h == kHues) h = hues.size() % kHues;
    }
    taken[h] = true;
    hues.push_back(h);
  }
  return hues;
}

Eigen::Vector4d case_rgba(std::size_t hue, double shade) {
  static const Eigen::Vector3d dark[kHues] = {{0.05, 0.25, 0.70}, {0.75, 0.10, 0.08}, {0.10, 0.50, 0.15},
                                         {0.45, 0.15, 0.55}, {0.50, 0.30, 0.10}, {0.30, 0.30, 0.30}};
  static const Eigen::Vector3d light[kHues] = {{0.35, 0.65, 0.98}, {0.97, 0.50, 0.50}, {0.45, 0.80, 0.35},
                                          {0.80, 0.50, 0.85}, {0.85, 0.65, 0.35}, {0.65, 0.65, 0.65}};
  const std::size_t h = hue % std::size(dark);
  const double w = std::clamp(shade, 0.0, 1.0);
  const Eigen::Vector3d rgb = dark[h] * (1.0 - w) + light[h] * w;
  return {rgb.x(), rgb.y(), rgb.z(), 1.0};
}

}  // namespace phd::render
