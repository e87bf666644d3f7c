// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/live_signals.h"

#include <cmath>

#include "experiments/analysis.h"

namespace phd::gui {

void Ring::push(double v) {
  if (size_ < data_.size()) {
    data_[(head_ + size_) % data_.size()] = v;
    ++size_;
  } else {
    data_[head_] = v;
    head_ = (head_ + 1) % data_.size();
  }
}

std::vector<double> Ring::tail(std::size_t n) const {
  n = std::min(n, size_);
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = (*this)[size_ - n + i];
  return out;
}

LiveSignals::LiveSignals(int num_cases, double dt_s) : dt_s_(dt_s) {
  const auto capacity = static_cast<std::size_t>(std::ceil(kRecordWindow_s / dt_s)) + 1;
  cases_.resize(static_cast<std::size_t>(num_cases), Case{Ring(capacity), Ring(capacity), Ring(capacity), Ring(capacity), {}});
}

void LiveSignals::clear() {
  for (Case& c : cases_) {
    c.t.clear(), c.q.clear(), c.tau.clear(), c.disp.clear();
    c.damping = LiveDamping{};
  }
}

void LiveSignals::record(int c, double t_s, double q_rad, double tau_Nm, double disp_rad) {
  Case& k = cases_[c];
  k.t.push(t_s), k.q.push(q_rad), k.tau.push(tau_Nm), k.disp.push(disp_rad);
}

void LiveSignals::update_damping(int c, double k_Nm_per_rad, double min_swing_rad) {
  Case& k = cases_[c];
  LiveDamping d;
  const std::vector<double> disp = k.disp.tail(k.disp.size());
  const std::vector<double> tau = k.tau.tail(k.tau.size());
  bool finite = std::isfinite(k_Nm_per_rad) && k_Nm_per_rad > 0.0;
  for (std::size_t i = 0; finite && i < disp.size(); ++i) finite = std::isfinite(disp[i]) && std::isfinite(tau[i]);
  if (finite && disp.size() > 2) {
    const std::vector<exp::LoopCycle> cycles = exp::response_cycles(dt_s_, disp, tau, k_Nm_per_rad, min_swing_rad);
    d.cycles = static_cast<int>(cycles.size());
    if (!cycles.empty()) {
      const exp::LoopCycle& last = cycles.back();
      d.zeta = last.zeta;
      d.f_hz = last.f_hz;
      d.amplitude_rad = last.amplitude_rad;
      d.loop_disp_rad.assign(disp.begin() + last.begin, disp.begin() + last.end);
      d.loop_tau_Nm.assign(tau.begin() + last.begin, tau.begin() + last.end);
    }
  }
  k.damping = std::move(d);
}

}  // namespace phd::gui
