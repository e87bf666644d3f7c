// SPDX-License-Identifier: BSD-3-Clause
// Excitation and reference signals of the experiments.
//
//   Exponential chirp (eq. 12):  f(t) = f0 (f1/f0)^(t/T),
//                                phi(t) = 2 pi f0 T / ln(f1/f0) * ((f1/f0)^(t/T) - 1),
//                                u(t) = A sin(phi(t)) for 0 <= t - t0 <= T, 0 outside.
#pragma once

#include <cmath>

namespace phd::exp {

struct Chirp {
  double f0_hz = 0.05;
  double f1_hz = 5.0;
  double duration_s = 60.0;   // T
  double amplitude = 1.0;     // A, in the unit of the signal (N m for a torque)
  double start_s = 0.0;       // t0

  double frequency_hz(double t_s) const {
    return f0_hz * std::pow(f1_hz / f0_hz, (t_s - start_s) / duration_s);
  }
  double phase_rad(double t_s) const {
    const double tau = t_s - start_s;
    const double L = std::log(f1_hz / f0_hz);
    return 2.0 * M_PI * f0_hz * duration_s / L * (std::exp(L * tau / duration_s) - 1.0);
  }
  double value(double t_s) const {
    const double tau = t_s - start_s;
    if (tau < 0.0 || tau > duration_s) return 0.0;
    return amplitude * std::sin(phase_rad(t_s));
  }
  // Time at which the phase reaches phi (inverse of phase_rad).
  double time_at_phase(double phi_rad) const {
    const double L = std::log(f1_hz / f0_hz);
    return start_s + duration_s / L * std::log(1.0 + phi_rad * L / (2.0 * M_PI * f0_hz * duration_s));
  }
};

// A rectangular pulse of total impulse I over width w starting at t0: value I/w on [t0, t0 + w).
struct Pulse {
  double impulse = 0.0;       // N m s (torque) or N s (force) or rad s (a command)
  double start_s = 1.0;
  double width_s = 0.01;
  double value(double t_s) const {
    return (t_s >= start_s && t_s < start_s + width_s) ? impulse / width_s : 0.0;
  }
};

}  // namespace phd::exp
