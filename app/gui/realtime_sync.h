// SPDX-License-Identifier: BSD-3-Clause
// Simulation time kept in step with the wall clock, as MuJoCo's simulate does it: the physics advances
// while (sim - sync_sim) < speed * (wall - sync_wall), at most a frame's budget of wall time per frame,
// and the reference point is taken again (re-synchronised) on the first frame after a pause or a speed
// change, and when a frame ends more than kMaxDrift_s of simulated time away from its target (checked
// after the frame's stepping: at 16x one frame's share, 0.27 s, is more than the threshold itself).
// Pure arithmetic over the times it is given, so it is tested without a clock or a window.
//
//   RealtimeSync sync;
//   sync.begin_frame(now_s, session.time_s());
//   while (sync.want_tick(session.time_s()) && clock() - now_s < sync.budget_s()) session.step(1);
//   sync.end_frame(clock(), session.time_s(), /*budget_exhausted=*/...);
#pragma once

#include <deque>
#include <string>
#include <utility>

namespace phd::gui {

class RealtimeSync {
 public:
  static constexpr double kMaxDrift_s = 0.1;     // simulated seconds off target before re-synchronising
  static constexpr int kSlowest = -4, kFastest = 4;  // speed levels: 2^level, 1/16x .. 16x

  // Speed: 2^level times real time, or as fast as possible (every frame spends its whole budget).
  int level() const { return level_; }
  bool as_fast_as_possible() const { return max_speed_; }
  double speed() const;                          // requested real-time factor; 0 when as fast as possible
  void slower();                                 // one level down (from "as fast as possible": 16x)
  void faster();                                 // one level up; above 16x: as fast as possible
  void set_level(int level);                     // clamped to [kSlowest, kFastest]
  void set_as_fast_as_possible(bool on);
  std::string speed_text() const;                // "1x", "1/4x", "16x", "max"

  // Wall time a frame may spend stepping [s]: 0.7 of the display's frame period (MuJoCo's share).
  void set_refresh_hz(double hz);
  double budget_s() const { return budget_s_; }

  // A pause, a reset or any jump of sim time: the next frame re-synchronises and the measured speed
  // starts again. (A speed change does the same.)
  void restart();

  // Starts a frame at wall time now_s with the simulation at sim_s; synchronises if needed.
  void begin_frame(double now_s, double sim_s);
  // Whether one more tick is due (the simulation is behind the wall clock's target).
  bool want_tick(double sim_s) const;
  // Ends the frame: budget_exhausted says the loop stopped on the budget with ticks still due.
  void end_frame(double now_s, double sim_s, bool budget_exhausted);

  long resyncs() const { return resyncs_; }      // times the reference was taken again (first included)
  // Measured real-time factor: simulated over wall time while running, over about the last second; 0
  // before a second has been measured.
  double measured_speed() const;
  // True when physics could not keep up over the last second (most frames ran out of budget).
  bool lagging() const;

 private:
  int level_ = 0;
  bool max_speed_ = false;
  double budget_s_ = 0.7 / 60.0;
  bool synced_ = false;
  double sync_wall_s_ = 0.0, sync_sim_s_ = 0.0, frame_wall_s_ = 0.0;
  long resyncs_ = 0;
  struct FrameRecord {
    double wall_s, sim_s;
    bool exhausted;
  };
  std::deque<FrameRecord> history_;              // frames of the last second since the last restart()
};

}  // namespace phd::gui
