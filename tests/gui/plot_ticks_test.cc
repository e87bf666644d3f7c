// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/plot_ticks.h"

#include <gtest/gtest.h>

namespace phd::gui {
namespace {

// A joint angle moving by 2e-4 rad about -0.949 rad (DRACO's hip pitch standing) read "-0.949" at every
// tick with 3 digits; 5 tell them apart (-0.94915, -0.9491, ...). Ranges 3 digits resolve keep 3.
TEST(PlotTicks, SmallMotionsAboutLargeValuesGetTheDigitsThatTellTicksApart) {
  EXPECT_EQ(y_tick_digits(-0.94915, -0.94895), 5);
  EXPECT_EQ(y_tick_digits(-0.114, 0.109), 3);
  EXPECT_EQ(y_tick_digits(-1.0, 1.0), 3);
  EXPECT_EQ(y_tick_digits(1.0, 1.0 + 1e-12), 8);  // at most 8
}

}  // namespace
}  // namespace phd::gui
