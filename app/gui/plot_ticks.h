// SPDX-License-Identifier: BSD-3-Clause
// Tick labels of the window's plots (plots.cc).
#pragma once

namespace phd::gui {

// The significant digits ("%.*g") the five y tick labels of [lo, hi] need to differ from each other: 3,
// or more (at most 8) for a small motion about a large value, such as a standing robot's joint angle.
int y_tick_digits(double lo, double hi);

}  // namespace phd::gui
