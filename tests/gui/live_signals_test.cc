// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/live_signals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace phd::gui {
namespace {

TEST(Ring, KeepsTheLatestSamplesOldestFirst) {
  Ring r(3);
  for (int i = 1; i <= 5; ++i) r.push(i);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], 3.0);
  EXPECT_EQ(r.back(), 5.0);
  EXPECT_EQ(r.tail(2), (std::vector<double>{4.0, 5.0}));
}

// A steady viscous response at frequency f: tau = k x + b xdot over x = X sin(wt) gives, per cycle,
// E = pi b w X^2, so zeta_eq14 = b w / (2 k).
TEST(LiveSignals, DampingOfASteadyLoopIsEq14) {
  const double dt = 1e-3, k = 20.0, b = 0.4, f = 1.6, X = 0.05, w = 2 * std::numbers::pi * f;
  LiveSignals live(1, dt);
  for (int i = 0; i < 12000; ++i) {
    const double t = i * dt, x = X * std::sin(w * t);
    live.record(0, t, -x, k * x + b * X * w * std::cos(w * t), x);
  }
  live.update_damping(0, k);
  const LiveDamping& d = live.damping(0);
  EXPECT_GT(d.cycles, 10);
  EXPECT_NEAR(d.zeta, b * w / (2 * k), 0.01 * b * w / (2 * k));
  EXPECT_NEAR(d.f_hz, f, 0.02);
  EXPECT_NEAR(d.loop_disp_rad.size(), 1.0 / (f * dt), 2.0);
  EXPECT_EQ(live.time_s(0).size(), 12000u);  // 12 s fits the 20 s record
}

TEST(LiveSignals, NoCycleNoZetaAndNonFiniteSamplesGiveNone) {
  LiveSignals live(2, 1e-3);
  for (int i = 0; i < 100; ++i) live.record(0, i * 1e-3, 0.0, 0.0, 0.0);
  live.update_damping(0, 20.0);
  EXPECT_TRUE(std::isnan(live.damping(0).zeta));
  for (int i = 0; i < 5000; ++i) live.record(1, i * 1e-3, 0.0, i == 100 ? NAN : std::sin(i * 0.01), std::sin(i * 0.01));
  live.update_damping(1, 20.0);
  EXPECT_TRUE(std::isnan(live.damping(1).zeta));
  EXPECT_EQ(live.damping(1).cycles, 0);
}

}  // namespace
}  // namespace phd::gui
