// SPDX-License-Identifier: BSD-3-Clause
// What the window plots while a session runs: per case, a rolling record of time, joint angle,
// torque and displacement (q_des - q), and the live damping ratio of eq. 14 on each complete cycle of
// the response (the batch analysis' response_cycles over the record), with the latest cycle's
// torque-displacement loop.
//
//   LiveSignals live(num_cases, dt_s);
//   live.record(c, t_s, q_rad, tau_Nm, disp_rad);    // every tick of every case
//   live.update_damping(c, k_Nm_per_rad);             // now and then (cheap: a few ms per 20 s record)
//   live.damping(c).zeta                              // NaN until a cycle is complete
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace phd::gui {

// A fixed-capacity ring of samples, oldest first when read.
class Ring {
 public:
  explicit Ring(std::size_t capacity = 1) : data_(capacity) {}
  void push(double v);
  void clear() { size_ = 0, head_ = 0; }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return data_.size(); }
  double operator[](std::size_t i) const { return data_[(head_ + i) % data_.size()]; }  // 0: oldest
  double back() const { return (*this)[size_ - 1]; }
  std::vector<double> tail(std::size_t n) const;  // the last min(n, size) samples, oldest first

 private:
  std::vector<double> data_;
  std::size_t size_ = 0, head_ = 0;
};

struct LiveDamping {
  double zeta = std::numeric_limits<double>::quiet_NaN();  // eq. 14 on the latest complete cycle
  double f_hz = std::numeric_limits<double>::quiet_NaN();  // that cycle's own frequency
  double amplitude_rad = std::numeric_limits<double>::quiet_NaN();
  int cycles = 0;                                           // complete cycles found in the record
  std::vector<double> loop_disp_rad, loop_tau_Nm;           // the latest cycle's loop
};

class LiveSignals {
 public:
  static constexpr double kPlotWindow_s = 10.0;     // the plots' rolling window
  static constexpr double kRecordWindow_s = 20.0;   // kept for the cycle analysis (slow cycles)

  LiveSignals(int num_cases, double dt_s);
  int num_cases() const { return static_cast<int>(cases_.size()); }
  void clear();
  void record(int c, double t_s, double q_rad, double tau_Nm, double disp_rad);
  const Ring& time_s(int c) const { return cases_[c].t; }
  const Ring& q_rad(int c) const { return cases_[c].q; }
  const Ring& tau_Nm(int c) const { return cases_[c].tau; }
  const Ring& disp_rad(int c) const { return cases_[c].disp; }

  // Runs the cycle analysis over the record of case c with the controller's stiffness k [N m/rad].
  // Cycles must swing at least min_swing_rad about the mean (noise is not a cycle).
  void update_damping(int c, double k_Nm_per_rad, double min_swing_rad = 1e-4);
  const LiveDamping& damping(int c) const { return cases_[c].damping; }

 private:
  struct Case {
    Ring t, q, tau, disp;
    LiveDamping damping;
  };
  double dt_s_;
  std::vector<Case> cases_;
};

}  // namespace phd::gui
