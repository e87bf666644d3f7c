// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/plot_ticks.h"

#include <gtest/gtest.h>

#include <cmath>

namespace phd::gui {
namespace {

std::vector<std::string> labels(const std::vector<AxisTick>& t) {
  std::vector<std::string> out;
  for (const AxisTick& k : t) out.push_back(k.label);
  return out;
}

// Round values inside the range: time 20..30 s in 5 s steps (the even split read 20 22 25 27 30), a
// range across zero with an exact "0" (the split gave 1.27e-05), a torque axis in 0.005 steps.
TEST(PlotTicks, RoundValuesInsideTheRange) {
  EXPECT_EQ(labels(axis_ticks(19.7, 30.0, 4)), (std::vector<std::string>{"20", "25", "30"}));
  EXPECT_EQ(labels(axis_ticks(-0.0035, 0.0035, 4, 3)), (std::vector<std::string>{"-0.002", "0", "0.002"}));
  const auto t = axis_ticks(-0.0093, 0.0196, 4, 3);  // steps of 0.01 leave 2 ticks: 0.005
  ASSERT_GE(t.size(), 3u);
  for (const AxisTick& k : t) {
    EXPECT_GE(k.value, -0.0093);
    EXPECT_LE(k.value, 0.0196);
    EXPECT_NEAR(k.value / 0.005, std::round(k.value / 0.005), 1e-9) << k.label;
  }
}

// A joint angle moving by 6e-5 rad about -0.949 rad (DRACO's hip pitch standing): the labels differ.
TEST(PlotTicks, SmallMotionsAboutLargeValuesGetTheDigitsThatTellTicksApart) {
  const auto t = axis_ticks(-0.94933, -0.94927, 4, 3);
  ASSERT_GE(t.size(), 3u);
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NE(t[i].label, t[i - 1].label);
  EXPECT_EQ(t.front().label, "-0.94932");
  const auto tiny = axis_ticks(1.0, 1.0 + 1e-9, 4);  // beyond the figures' 6 decimals
  ASSERT_GE(tiny.size(), 2u);
  for (std::size_t i = 1; i < tiny.size(); ++i) EXPECT_NE(tiny[i].label, tiny[i - 1].label);
}

}  // namespace
}  // namespace phd::gui
