// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/plot_ticks.h"

#include <cstdio>

#include "render/figure.h"

namespace phd::gui {
namespace {

bool neighbours_differ(const std::vector<AxisTick>& t) {
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (t[i].label == t[i - 1].label) return false;
  }
  return true;
}

}  // namespace

std::vector<AxisTick> axis_ticks(double lo, double hi, int target, std::size_t min_ticks) {
  std::vector<double> values = render::linear_ticks(lo, hi, target);
  for (int finer = 2 * target; values.size() < min_ticks && finer <= 8 * target; finer *= 2) {
    values = render::linear_ticks(lo, hi, finer);
  }
  std::vector<AxisTick> ticks;
  const double step = values.size() > 1 ? values[1] - values[0] : hi - lo;
  for (double v : values) ticks.push_back({v, render::tick_label(v, step)});
  for (int digits = 3; !neighbours_differ(ticks) && digits <= 12; ++digits) {
    for (AxisTick& t : ticks) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.*g", digits, t.value);
      t.label = t.value == 0.0 ? "0" : buf;
    }
  }
  return ticks;
}

}  // namespace phd::gui
