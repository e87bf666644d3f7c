// SPDX-License-Identifier: BSD-3-Clause
// Closed-form checks of the impedance laws (eq. 7, 8, 10, 26), filters and the sensor model.
#include "controllers/impedance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "controllers/joint_impedance.h"
#include "controllers/signal_filters.h"

namespace phd::ctrl {
namespace {

TEST(Impedance, PdIsSpringPlusViscousDamper) {
  const PdParams p{20.0, 0.5};
  const ImpedanceTorque t = pd_torque(p, 0.1, -0.4);
  EXPECT_DOUBLE_EQ(t.spring_Nm, 2.0);
  EXPECT_DOUBLE_EQ(t.damping_Nm, -0.2);
  EXPECT_DOUBLE_EQ(t.total_Nm(), 1.8);
}

TEST(Impedance, HyperbolaWithZeroLambdaEqualsReid) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double eta = 0.2;
  const HyperbolaParams h{15.0, eta * M_PI / 2.0, 0.0};
  const ReidParams r{15.0, eta};
  for (int i = 0; i < 1000; ++i) {
    const double q = u(rng), qd = u(rng);
    EXPECT_NEAR(hyperbola_torque(h, q, qd).total_Nm(), reid_torque(r, q, qd).total_Nm(), 1e-12);
  }
}

TEST(Impedance, PhdTendsToReidWhenNAndDVanish) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double eta = 0.25;
  const PhdParams p{30.0, eta * M_PI / 2.0, 0.0, 1e-12};
  const ReidParams r{30.0, eta};
  for (int i = 0; i < 1000; ++i) {
    const double q = u(rng), qd = u(rng);
    // The only difference is the d-smoothing: |error| = k beta |q| d / (|qd| + d).
    const double bound = p.k_Nm_per_rad * p.beta * std::abs(q) * p.d_rad_s / (std::abs(qd) + p.d_rad_s);
    EXPECT_NEAR(phd_torque(p, q, qd).total_Nm(), reid_torque(r, q, qd).total_Nm(), bound + 1e-12);
  }
  // And the difference vanishes linearly with d.
  auto err = [&](double d) {
    const PhdParams pd{30.0, eta * M_PI / 2.0, 0.0, d};
    return std::abs(phd_torque(pd, 0.3, 0.2).total_Nm() - reid_torque(r, 0.3, 0.2).total_Nm());
  };
  const double kbq = 30.0 * eta * M_PI / 2.0 * 0.3;
  for (double d : {1e-3, 1e-6, 1e-9}) EXPECT_NEAR(err(d), kbq * d / (0.2 + d), 1e-12);
}

TEST(Impedance, ProactiveAndReactiveStiffness) {
  const PhdParams p{20.0, 0.3, 0.0, 1e-9};
  const double dq = 0.2;
  // Moving away from the set point (dq and dqd of the same sign): reactive k(1 + beta).
  EXPECT_NEAR(phd_torque(p, dq, 0.5).total_Nm() / dq, 20.0 * 1.3, 1e-6);
  EXPECT_NEAR(phd_torque(p, -dq, -0.5).total_Nm() / -dq, 20.0 * 1.3, 1e-6);
  // Moving back toward it: proactive k(1 - beta).
  EXPECT_NEAR(phd_torque(p, dq, -0.5).total_Nm() / dq, 20.0 * 0.7, 1e-6);
  EXPECT_NEAR(phd_torque(p, -dq, 0.5).total_Nm() / -dq, 20.0 * 0.7, 1e-6);
}

// Energy dissipated per cycle of a sinusoid by the hysteretic term: 2 k beta A^2, so zeta = beta/pi.
TEST(Impedance, HysteresisDissipatesTwoKBetaASquaredPerCycle) {
  const double k = 20.0, beta = 0.3, A = 0.05, w = 2.0 * M_PI * 1.3;
  const PhdParams p{k, beta, 0.0, 1e-9};
  const int n = 200000;
  const double dt = 2.0 * M_PI / w / n;
  double energy = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t0 = i * dt, t1 = (i + 1) * dt, tm = 0.5 * (t0 + t1);
    const double x0 = A * std::sin(w * t0), x1 = A * std::sin(w * t1);
    const double xm = A * std::sin(w * tm), vm = A * w * std::cos(w * tm);
    energy += phd_torque(p, xm, vm).total_Nm() * (x1 - x0);  // midpoint rule for the loop integral
  }
  EXPECT_NEAR(energy, 2.0 * k * beta * A * A, 1e-6 * 2.0 * k * beta * A * A + 1e-9);
  EXPECT_NEAR(energy / (2.0 * M_PI * k * A * A), beta / M_PI, 1e-6);
}

TEST(Impedance, TorqueIsFiniteAtZeroVelocity) {
  const PhdParams with_d{20.0, 0.3, 0.05, 1e-3};
  EXPECT_TRUE(std::isfinite(phd_torque(with_d, 0.1, 0.0).total_Nm()));
  EXPECT_DOUBLE_EQ(phd_torque(with_d, 0.1, 0.0).damping_Nm, 0.0);
  // Continuous through dqd = 0 when d > 0: the damping term is bounded by (k beta |dq| + n) |dqd| / d.
  EXPECT_NEAR(phd_torque(with_d, 0.1, 1e-9).total_Nm(), 2.0, 1e-5);
  const PhdParams no_d{20.0, 0.3, 0.05, 0.0};
  EXPECT_TRUE(std::isfinite(phd_torque(no_d, 0.1, 0.0).total_Nm()));
  EXPECT_TRUE(std::isfinite(phd_torque(no_d, 0.0, 0.0).total_Nm()));
  // With n > 0 the torque at dq = 0 is +-n, not a singular value.
  EXPECT_NEAR(phd_torque(no_d, 0.0, 1.0).total_Nm(), 0.05, 1e-12);
}

TEST(Impedance, EpsilonAndMatchedStiffness) {
  EXPECT_DOUBLE_EQ(beta_from_epsilon(1.0), 0.0);
  EXPECT_NEAR(beta_from_epsilon(0.5), 1.0 / 3.0, 1e-15);
  EXPECT_THROW(beta_from_epsilon(-1.0), std::invalid_argument);
  EXPECT_THROW(beta_from_epsilon(1.5), std::invalid_argument);
  EXPECT_DOUBLE_EQ(matched_phd_stiffness(14.0, 0.3), 20.0);
  // Matched PHD's proactive stiffness equals PD's k (eq. 26).
  const PhdParams p{matched_phd_stiffness(14.0, 0.3), 0.3, 0.0, 1e-9};
  EXPECT_NEAR(phd_torque(p, 0.1, -1.0).total_Nm() / 0.1, 14.0, 1e-6);
}

TEST(Impedance, ValidateNamesTheField) {
  PhdParams p;
  p.beta = 1.2;
  try {
    p.validate();
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("beta"), std::string::npos);
  }
  p.beta = 0.3;
  p.d_rad_s = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  PdParams pd;
  pd.b_Nms_per_rad = -0.1;
  EXPECT_THROW(pd.validate(), std::invalid_argument);
}

TEST(JointImpedance, NominalZeta) {
  JointImpedance law;
  law.type = ImpedanceType::Pd;
  law.pd = {20.0, 2.0 * 0.1 * std::sqrt(20.0 * 0.5)};
  EXPECT_NEAR(law.nominal_zeta(0.5), 0.1, 1e-12);
  law.type = ImpedanceType::Phd;
  law.phd.beta = 0.3;
  EXPECT_NEAR(law.nominal_zeta(123.0), 0.3 / M_PI, 1e-15);
}

double steady_amplitude(SecondOrderLowPass f, double w, double dt) {
  double peak = 0.0;
  const int n = static_cast<int>(40.0 * 2.0 * M_PI / w / dt);
  for (int i = 0; i < n; ++i) {
    const double y = f.step(std::sin(w * i * dt));
    if (i > n / 2) peak = std::max(peak, std::abs(y));
  }
  return peak;
}

TEST(LowPass, UnitDcGainAndMinus3DbAtCutoff) {
  const LowPassParams p{120.0};
  SecondOrderLowPass f(p, 1e-3);
  double y = 0.0;
  for (int i = 0; i < 1000; ++i) y = f.step(2.5);
  EXPECT_NEAR(y, 2.5, 1e-12);
  EXPECT_NEAR(steady_amplitude(SecondOrderLowPass(p, 1e-3), 120.0, 1e-3), std::sqrt(0.5), 2e-3);
  // Two poles: -40 dB per decade well above the cut-off (bilinear warping makes it steeper near Nyquist).
  EXPECT_LT(steady_amplitude(SecondOrderLowPass(p, 1e-3), 1200.0, 1e-3), 0.011);
  EXPECT_THROW(SecondOrderLowPass(LowPassParams{5000.0}, 1e-3), std::invalid_argument);
}

TEST(Sensor, SeededNoiseIsReproducibleAndHasTheRightSpread) {
  SensorModel a({0.01, 0.0}, 42), b({0.01, 0.0}, 42), c({0.01, 0.0}, 43);
  double sum = 0.0, sum2 = 0.0;
  bool differs = false;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.measure(1.0);
    EXPECT_EQ(x, b.measure(1.0));
    differs |= x != c.measure(1.0);
    sum += x - 1.0;
    sum2 += (x - 1.0) * (x - 1.0);
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / n, 0.0, 1e-4);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.01, 2e-4);
  SensorModel q({0.0, 0.001}, 1);
  EXPECT_DOUBLE_EQ(q.measure(0.12345), 0.123);
}

}  // namespace
}  // namespace phd::ctrl
