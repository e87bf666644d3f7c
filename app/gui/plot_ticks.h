// SPDX-License-Identifier: BSD-3-Clause
// Tick positions and labels of the window's plots (plots.cc).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace phd::gui {

struct AxisTick {
  double value;       // data units, inside the range
  std::string label;  // "-0.9493", "22.5", "0", "1e-05"
};

// Ticks at round values (1, 2, 2.5 or 5 x 10^k apart, as the figures' render::linear_ticks) inside
// [lo, hi], about `target` intervals (finer steps until there are at least `min_ticks`), labelled as
// the figures label them, or with the fewest
// significant digits (up to 12) that tell neighbours apart when those labels would repeat (a small
// motion about a large value, such as a standing robot's joint angle).
std::vector<AxisTick> axis_ticks(double lo, double hi, int target, std::size_t min_ticks = 2);

}  // namespace phd::gui
