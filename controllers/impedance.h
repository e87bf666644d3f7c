// SPDX-License-Identifier: BSD-3-Clause
// Joint impedance laws of the paper, as pure functions of (parameters, displacement, velocity).
//
//   dq  = q_des - q        [rad]      joint displacement error
//   dqd = qd_des - qd      [rad/s]    joint velocity error
//
//   PD          tau = k*dq + b*dqd                                        (classic)
//   PHD, eq.10  tau = k*dq + (k*beta*|dq| + n) * dqd / (|dqd| + d)        (Proportional-and-Hysteretic-Damping)
//   hyperbola   f   = k*q + sign(qd) * sqrt(lambda + (beta*k*q)^2)        (eq. 7)
//   Reid, eq.8  f   = k * (1 + sign(q*qd) * eta*pi/2) * q                 (non-causal reference)
//
// PHD's two effective stiffnesses are "proactive" k(1-beta) (moving back toward the set point) and
// "reactive" k(1+beta) (moving away). With n = 0 and d -> 0 it tends to Reid's model with
// beta = eta*pi/2, and on a sinusoid of amplitude A it dissipates 2*k*beta*A^2 per cycle, the loss of
// a complex stiffness k(1 + j*2*beta/pi): damping ratio zeta = beta/pi, independent of the inertia.
// beta may be given through epsilon in (-1, 1]: beta = (1 - eps)/(1 + eps).
// Matched stiffness, eq. 26: k_PHD = k_PD/(1 - beta), so that PHD's proactive stiffness equals PD's k.
#pragma once

#include <cmath>
#include <string>

namespace phd::ctrl {

struct PdParams {
  double k_Nm_per_rad = 20.0;    // stiffness
  double b_Nms_per_rad = 1.0;    // viscous damping
  // Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

struct PhdParams {
  double k_Nm_per_rad = 20.0;    // stiffness k
  double beta = 0.3;             // hysteresis ratio, [0, 1): proactive k(1-beta), reactive k(1+beta)
  double n_Nm = 0.0;             // smoothing offset n >= 0 (keeps the torque away from a singular value)
  double d_rad_s = 1e-3;         // velocity smoothing d >= 0 (linear behaviour while |dqd| < d)
  void validate() const;
};

struct HyperbolaParams {
  double k_Nm_per_rad = 20.0;
  double beta = 0.3;
  double lambda_Nm2 = 0.0;       // lambda >= 0 [N^2 m^2]: spreads the hyperbola's foci
  void validate() const;
};

struct ReidParams {
  double k_Nm_per_rad = 20.0;
  double eta = 0.3 * 2.0 / M_PI; // frequency-independent loss factor
  void validate() const;
};

// Torque split into its parts, so that outputs and plots can show each term.
struct ImpedanceTorque {
  double spring_Nm = 0.0;        // k*dq
  double damping_Nm = 0.0;       // viscous or hysteretic part
  double total_Nm() const { return spring_Nm + damping_Nm; }
};

// beta = (1 - eps)/(1 + eps), eps in (-1, 1]; throws std::invalid_argument outside.
double beta_from_epsilon(double epsilon);
// Eq. 26: k_PHD = k_PD / (1 - beta), beta != 1.
double matched_phd_stiffness(double k_pd_Nm_per_rad, double beta);

// The laws. Inline: they run once per joint per tick.
inline ImpedanceTorque pd_torque(const PdParams& p, double dq_rad, double dqd_rad_s) {
  return {p.k_Nm_per_rad * dq_rad, p.b_Nms_per_rad * dqd_rad_s};
}

// Eq. 10. With d == 0 the ratio dqd/|dqd| is taken as sign(dqd), 0 at dqd == 0, so the torque is finite.
inline ImpedanceTorque phd_torque(const PhdParams& p, double dq_rad, double dqd_rad_s) {
  const double denom = std::abs(dqd_rad_s) + p.d_rad_s;
  const double ratio = denom > 0.0 ? dqd_rad_s / denom : 0.0;
  return {p.k_Nm_per_rad * dq_rad, (p.k_Nm_per_rad * p.beta * std::abs(dq_rad) + p.n_Nm) * ratio};
}

inline double sign_of(double x) { return (x > 0.0) - (x < 0.0); }

// Eq. 7, written for the displacement convention of eq. 10 (restoring toward the set point).
inline ImpedanceTorque hyperbola_torque(const HyperbolaParams& p, double dq_rad, double dqd_rad_s) {
  const double bkq = p.beta * p.k_Nm_per_rad * dq_rad;
  return {p.k_Nm_per_rad * dq_rad, sign_of(dqd_rad_s) * std::sqrt(p.lambda_Nm2 + bkq * bkq)};
}

// Eq. 8 (non-causal in general: it needs the sign of q*qd, which a real controller only has after the fact).
inline ImpedanceTorque reid_torque(const ReidParams& p, double dq_rad, double dqd_rad_s) {
  return {p.k_Nm_per_rad * dq_rad,
          p.k_Nm_per_rad * sign_of(dq_rad * dqd_rad_s) * p.eta * M_PI / 2.0 * dq_rad};
}

}  // namespace phd::ctrl
