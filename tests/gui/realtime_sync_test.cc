// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/realtime_sync.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace phd::gui {
namespace {

// Steps a simulated clock of dt through frames of frame_s wall time, each tick costing tick_cost_s.
struct Sim {
  double dt_s = 0.001, sim_s = 0.0, wall = 0.0;
  long ticks = 0;
  void frame(RealtimeSync& sync, double frame_s, double tick_cost_s) {
    sync.begin_frame(wall, sim_s);
    const double start = wall;
    bool exhausted = false;
    while (sync.want_tick(sim_s)) {
      if (wall - start >= sync.budget_s()) {
        exhausted = true;
        break;
      }
      sim_s += dt_s, wall += tick_cost_s, ++ticks;
    }
    wall = std::max(wall, start + frame_s);
    sync.end_frame(wall, sim_s, exhausted);
  }
};

TEST(RealtimeSync, FollowsTheWallClockAtEachSpeed) {
  for (int level = RealtimeSync::kSlowest; level <= RealtimeSync::kFastest; ++level) {
    RealtimeSync sync;
    sync.set_level(level);
    Sim sim;
    for (int f = 0; f < 120; ++f) sim.frame(sync, 1.0 / 60.0, 1e-6);
    const double speed = std::ldexp(1.0, level);
    EXPECT_NEAR(sim.sim_s, sim.wall * speed, speed / 60.0 + 2e-3) << sync.speed_text();
    EXPECT_NEAR(sync.measured_speed(), speed, 0.05 * speed + 2e-3) << sync.speed_text();
    EXPECT_FALSE(sync.lagging());
    EXPECT_EQ(sync.resyncs(), 1);
  }
}

TEST(RealtimeSync, SlowPhysicsSpendsTheBudgetAndSaysSo) {
  RealtimeSync sync;
  sync.set_refresh_hz(60.0);
  Sim sim;
  // A tick (1 ms of simulation) costs 2 ms: about 6 ticks fit the 11.7 ms budget of a 16.7 ms frame.
  for (int f = 0; f < 120; ++f) sim.frame(sync, 1.0 / 60.0, 2e-3);
  EXPECT_TRUE(sync.lagging());
  EXPECT_LT(sync.measured_speed(), 0.6);
  EXPECT_GT(sync.measured_speed(), 0.2);
  EXPECT_GT(sync.resyncs(), 1);  // re-synchronised when the drift passed 0.1 s
  // Never more than the budget (plus the one tick that crossed it) per frame.
  EXPECT_LE(sim.ticks, 120 * (static_cast<long>(sync.budget_s() / 2e-3) + 2));
}

TEST(RealtimeSync, SpeedLevelsAndAsFastAsPossible) {
  RealtimeSync sync;
  EXPECT_EQ(sync.speed_text(), "1x");
  for (int i = 0; i < 10; ++i) sync.slower();
  EXPECT_EQ(sync.speed_text(), "1/16x");
  for (int i = 0; i < 8; ++i) sync.faster();
  EXPECT_EQ(sync.speed_text(), "16x");
  sync.faster();
  EXPECT_TRUE(sync.as_fast_as_possible());
  EXPECT_EQ(sync.speed_text(), "max");
  sync.slower();
  EXPECT_EQ(sync.speed_text(), "16x");
}

TEST(RealtimeSync, AsFastAsPossibleFillsTheBudget) {
  RealtimeSync sync;
  sync.set_as_fast_as_possible(true);
  Sim sim;
  for (int f = 0; f < 60; ++f) sim.frame(sync, 1.0 / 60.0, 1e-6);
  EXPECT_GT(sim.sim_s, 100.0 * sim.wall);
}

TEST(RealtimeSync, RestartAfterAPauseDoesNotCatchUp) {
  RealtimeSync sync;
  Sim sim;
  for (int f = 0; f < 30; ++f) sim.frame(sync, 1.0 / 60.0, 1e-6);
  const double before = sim.sim_s;
  sim.wall += 5.0;  // paused for 5 s
  sync.restart();
  sim.frame(sync, 1.0 / 60.0, 1e-6);
  EXPECT_NEAR(sim.sim_s - before, sim.dt_s, 1e-12);  // one tick, not 5 s of catching up
}

}  // namespace
}  // namespace phd::gui
