// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/realtime_sync.h"

#include <algorithm>
#include <cmath>

namespace phd::gui {

namespace {
constexpr double kMeasureWindow_s = 1.0;  // wall time over which the real-time factor is measured
}

double RealtimeSync::speed() const { return max_speed_ ? 0.0 : std::ldexp(1.0, level_); }

void RealtimeSync::slower() {
  if (max_speed_) {
    max_speed_ = false;
    level_ = kFastest;
  } else {
    level_ = std::max(kSlowest, level_ - 1);
  }
  restart();
}

void RealtimeSync::faster() {
  if (level_ >= kFastest) max_speed_ = true;
  else level_ += 1;
  restart();
}

void RealtimeSync::set_level(int level) {
  level_ = std::clamp(level, kSlowest, kFastest);
  max_speed_ = false;
  restart();
}

void RealtimeSync::set_as_fast_as_possible(bool on) {
  max_speed_ = on;
  restart();
}

std::string RealtimeSync::speed_text() const {
  if (max_speed_) return "max";
  if (level_ >= 0) return std::to_string(1 << level_) + "x";
  return "1/" + std::to_string(1 << -level_) + "x";
}

void RealtimeSync::restart() {
  synced_ = false;
  history_.clear();
}

void RealtimeSync::set_refresh_hz(double hz) { budget_s_ = 0.7 / std::clamp(hz, 10.0, 500.0); }

void RealtimeSync::begin_frame(double now_s, double sim_s) {
  frame_wall_s_ = now_s;
  if (synced_ && (now_s < sync_wall_s_ || sim_s < sync_sim_s_)) synced_ = false;  // a clock or sim jump
  if (!synced_) {
    synced_ = true;
    sync_wall_s_ = now_s;
    sync_sim_s_ = sim_s;
    ++resyncs_;
  }
}

bool RealtimeSync::want_tick(double sim_s) const {
  if (max_speed_) return true;
  // MuJoCo takes one step on the frame that synchronises; the strict "<" below does the same once the
  // wall clock has moved on.
  return (sim_s - sync_sim_s_) < (frame_wall_s_ - sync_wall_s_) * speed() || sim_s == sync_sim_s_;
}

void RealtimeSync::end_frame(double now_s, double sim_s, bool budget_exhausted) {
  // What the frame left undone (or overdid), in simulated seconds: past kMaxDrift_s the reference is
  // taken again rather than caught up (a slow machine runs as fast as it can, never in bursts).
  if (!max_speed_) {
    const double drift_s = (frame_wall_s_ - sync_wall_s_) * speed() - (sim_s - sync_sim_s_);
    if (std::abs(drift_s) > kMaxDrift_s) synced_ = false;
  }
  history_.push_back({now_s, sim_s, budget_exhausted});
  while (history_.size() > 2 && history_.back().wall_s - history_[1].wall_s >= kMeasureWindow_s) history_.pop_front();
}

double RealtimeSync::measured_speed() const {
  if (history_.size() < 2) return 0.0;
  const double wall_s = history_.back().wall_s - history_.front().wall_s;
  if (wall_s < 0.5 * kMeasureWindow_s) return 0.0;
  return (history_.back().sim_s - history_.front().sim_s) / wall_s;
}

bool RealtimeSync::lagging() const {
  if (max_speed_ || history_.size() < 4) return false;
  const auto exhausted = std::count_if(history_.begin(), history_.end(), [](const FrameRecord& f) { return f.exhausted; });
  return 2 * exhausted > static_cast<long>(history_.size());
}

}  // namespace phd::gui
