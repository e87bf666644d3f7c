// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/plot_ticks.h"

#include <cstdio>
#include <string_view>

namespace phd::gui {

int y_tick_digits(double lo, double hi) {
  int digits = 3;
  for (; digits < 8; ++digits) {
    bool distinct = true;
    char a[32], b[32];
    for (int i = 0; i < 4 && distinct; ++i) {
      std::snprintf(a, sizeof a, "%.*g", digits, lo + (hi - lo) * i / 4.0);
      std::snprintf(b, sizeof b, "%.*g", digits, lo + (hi - lo) * (i + 1) / 4.0);
      distinct = std::string_view(a) != b;
    }
    if (distinct) break;
  }
  return digits;
}

}  // namespace phd::gui
