// SPDX-License-Identifier: BSD-3-Clause
// The PHD law (eq. 10) on a joint swinging A sin(w t) about its set point dissipates 2 k beta A^2 per cycle.
#include <cmath>
#include <cstdio>

#include "controllers/impedance.h"

int main() {
  const phd::ctrl::PhdParams phd{.k_Nm_per_rad = 20.0, .beta = 0.3};
  const double a_rad = 0.2, w_radps = 2.0 * M_PI, dt_s = 1e-5;
  const double expected_J = 2.0 * phd.k_Nm_per_rad * phd.beta * a_rad * a_rad;
  double dissipated_J = 0.0;
  for (double t_s = 0.0; t_s < 1.0; t_s += dt_s) {  // one period
    const double dq_rad = -a_rad * std::sin(w_radps * t_s), dqd_radps = -a_rad * w_radps * std::cos(w_radps * t_s);
    dissipated_J += phd::ctrl::phd_torque(phd, dq_rad, dqd_radps).damping_Nm * dqd_radps * dt_s;
  }
  std::printf("PHD law: %.4f J dissipated per cycle, 2 k beta A^2 = %.4f J\n", dissipated_J, expected_J);
  return std::abs(dissipated_J / expected_J - 1.0) < 0.01 ? 0 : 1;
}
