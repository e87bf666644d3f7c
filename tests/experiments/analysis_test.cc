// SPDX-License-Identifier: BSD-3-Clause
// Analysis against systems with known answers: an exact complex-stiffness FRF, a simulated linear
// mass-spring-damper under a chirp, analytic loops, and the step response of a second-order system.
#include "experiments/analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <thread>

namespace phd::exp {
namespace {

TEST(Analysis, FitRecoversAnExactComplexStiffnessModel) {
  ComplexStiffnessFit truth;
  truth.k = 20.0;
  truth.J = 0.19;
  truth.b = 0.12;
  truth.h = 2.5;
  Frf frf;
  for (double f = 0.05; f <= 5.0; f += 0.0167) {
    frf.f_hz.push_back(f);
    frf.h.push_back(truth.model(f));
  }
  const ComplexStiffnessFit fit = fit_complex_stiffness(frf, 0.1, 4.0);
  EXPECT_NEAR(fit.k, truth.k, 1e-6 * truth.k);
  EXPECT_NEAR(fit.J, truth.J, 1e-6 * truth.J);
  EXPECT_NEAR(fit.b, truth.b, 1e-6);
  EXPECT_NEAR(fit.h, truth.h, 1e-6);
  EXPECT_NEAR(fit.zeta(), truth.b / (2.0 * std::sqrt(truth.k * truth.J)) + truth.h / (2.0 * truth.k), 1e-9);
  EXPECT_LT(fit.rms_log_error, 1e-9);
}

// x'' = (u - k x - b x') / J, RK4 at 1 kHz, driven by the paper's exponential chirp.
struct Msd {
  double k, b, J;
  std::vector<double> u, x;
};

Msd simulate_msd(double k, double b, double J, const Chirp& chirp, double dt, int n) {
  Msd m{k, b, J, {}, {}};
  double x = 0.0, v = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = i * dt, u0 = chirp.value(t);
    m.u.push_back(u0);
    m.x.push_back(x);
    auto acc = [&](double xx, double vv) { return (u0 - k * xx - b * vv) / J; };
    const double a1 = acc(x, v), a2 = acc(x + 0.5 * dt * v, v + 0.5 * dt * a1);
    const double a3 = acc(x + 0.5 * dt * (v + 0.5 * dt * a1), v + 0.5 * dt * a2);
    const double a4 = acc(x + dt * (v + 0.5 * dt * a2), v + dt * a3);
    x += dt * (v + dt / 6.0 * (a1 + a2 + a3));
    v += dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
  }
  return m;
}

TEST(Analysis, ChirpFrfOfALinearSystemGivesItsDampingRatio) {
  const Chirp chirp{0.05, 5.0, 60.0, 0.3, 0.0};
  const double k = 20.0, J = 0.19, zeta = 0.08, b = 2.0 * zeta * std::sqrt(k * J);
  const Msd m = simulate_msd(k, b, J, chirp, 1e-3, 60000);
  const Frf frf = compute_frf(m.u, m.x, 1e-3, 0.05, 5.0);
  EXPECT_NEAR(frf.resolution_hz, 1.0 / 60.0, 1e-12);
  const ComplexStiffnessFit fit = fit_complex_stiffness(frf, 0.1, 4.0);
  EXPECT_NEAR(fit.k, k, 0.01 * k);
  EXPECT_NEAR(fit.J, J, 0.01 * J);
  EXPECT_NEAR(fit.zeta(), zeta, 0.03 * zeta);
  // PD "sync": the b that matches this FRF's magnitude is the true b.
  EXPECT_NEAR(match_pd_damping(frf, k, J, 0.1, 4.0), b, 0.03 * b);
  // Eq. 14 on the response's own loops near resonance: E / (2 pi k q_m^2) = b w / (2k) = zeta at w_n.
  std::vector<double> tau(m.x.size()), disp(m.x.size());
  for (size_t i = 0; i < m.x.size(); ++i) {
    disp[i] = -m.x[i];                       // displacement from the set point, q_des - q
    const double v = i + 1 < m.x.size() ? (m.x[i + 1] - m.x[i]) / 1e-3 : 0.0;
    tau[i] = k * disp[i] - b * v;            // the spring-damper's torque on the mass
  }
  const auto cycles = response_cycles(1e-3, disp, tau, k, 0.003);
  int used = 0;
  const double zl = loop_zeta(cycles, std::sqrt(k / J) / (2.0 * M_PI), 0.15, 0.5, &used);
  EXPECT_GE(used, 3);
  EXPECT_NEAR(zl, zeta, 0.1 * zeta);
}

TEST(Analysis, LoopEnergyOfAnEllipse) {
  // x = A sin(wt), tau = k x + c x': E per cycle = pi c w A^2 exactly; zeta = c w / (2k).
  const double A = 0.02, w = 2.0 * M_PI * 1.5, k = 10.0, c = 0.3, dt = 1e-4;
  std::vector<double> x, tau;
  for (int i = 0; i < 40000; ++i) {
    const double t = i * dt;
    x.push_back(A * std::sin(w * t));
    tau.push_back(k * x.back() + c * A * w * std::cos(w * t));
  }
  const auto cycles = response_cycles(dt, x, tau, k, 0.1 * A);
  ASSERT_GE(cycles.size(), 4u);
  for (const LoopCycle& cy : cycles) {
    EXPECT_NEAR(cy.f_hz, 1.5, 0.01);
    EXPECT_NEAR(cy.amplitude_rad, A, 1e-3 * A);
    EXPECT_NEAR(cy.energy_J, M_PI * c * w * A * A, 2e-3 * M_PI * c * w * A * A);
    EXPECT_NEAR(cy.zeta, c * w / (2.0 * k), 2e-3 * c * w / (2.0 * k));
  }
}

TEST(Analysis, StepMetricsOfASecondOrderSystem) {
  const double wn = 2.0 * M_PI, zeta = 0.2, dt = 1e-4, wd = wn * std::sqrt(1 - zeta * zeta);
  std::vector<double> y;
  for (int i = 0; i < 100000; ++i) {
    const double t = i * dt - 1.0;
    y.push_back(t < 0 ? 0.0 : 1.0 - std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta * wn / wd * std::sin(wd * t)));
  }
  const StepMetrics m = step_metrics(y, dt, 1.0, 0.0, 1.0);
  EXPECT_NEAR(m.overshoot_pct, 100.0 * std::exp(-zeta * M_PI / std::sqrt(1 - zeta * zeta)), 0.01);
  EXPECT_NEAR(m.peak_time_s, M_PI / wd, 1e-3);
  EXPECT_GT(m.settling_time_s, 3.0 / (zeta * wn) * 0.8);
  EXPECT_LT(m.settling_time_s, 4.5 / (zeta * wn));
  const ImpulseMetrics im = impulse_metrics(y, dt, 1.0, 0.0);
  EXPECT_NEAR(im.peak, 1.0 + m.overshoot_pct / 100.0, 1e-3);
}

}  // namespace
}  // namespace phd::exp

// FFTW plans are kept per length and alignment and evicted past a few: whichever plan runs, on
// whichever thread, the FRF is the same bits, and it is the DFT's ratio.
TEST(Analysis, FrfIsTheSameBitsWhateverPlanCacheStateAndThread) {
  auto signals = [](int n) {
    std::vector<double> u(n), y(n);
    for (int i = 0; i < n; ++i) {
      u[i] = std::sin(0.37 * i) + 0.2 * std::cos(1.9 * i);
      y[i] = 0.5 * std::sin(0.37 * i - 0.4) + 0.05 * std::cos(1.9 * i + 0.2);
    }
    return std::make_pair(u, y);
  };
  auto frf_of = [&](int n) {
    const auto [u, y] = signals(n);
    return phd::exp::compute_frf(u, y, 1e-3, 1.0, 400.0).h;
  };
  std::vector<std::vector<std::complex<double>>> first;
  for (int n = 64; n < 64 + 12; ++n) first.push_back(frf_of(n));  // more lengths than plans kept
  for (int n = 64 + 11; n >= 64; --n) EXPECT_TRUE(frf_of(n) == first[n - 64]) << "n = " << n;
  std::vector<std::vector<std::complex<double>>> other(12);
  std::thread t([&] {
    for (int n = 64; n < 64 + 12; ++n) other[n - 64] = frf_of(n);
  });
  for (int n = 64 + 11; n >= 64; --n) EXPECT_TRUE(frf_of(n) == first[n - 64]) << "n = " << n;
  t.join();
  for (int n = 64; n < 64 + 12; ++n) EXPECT_TRUE(other[n - 64] == first[n - 64]) << "thread, n = " << n;
  // Against the DFT written out, at n = 70: H(f_k) = Y_k / U_k.
  const int n = 70;
  const auto [u, y] = signals(n);
  const phd::exp::Frf frf = phd::exp::compute_frf(u, y, 1e-3, 1.0, 400.0);
  for (size_t j = 0; j < frf.f_hz.size(); ++j) {
    const int k = static_cast<int>(std::lround(frf.f_hz[j] * n * 1e-3));
    std::complex<double> U = 0.0, Y = 0.0;
    for (int i = 0; i < n; ++i) {
      const std::complex<double> w = std::polar(1.0, -2.0 * M_PI * k * i / n);
      U += u[i] * w;
      Y += y[i] * w;
    }
    EXPECT_NEAR(std::abs(frf.h[j] - Y / U), 0.0, 1e-9 * std::abs(Y / U)) << "bin " << k;
  }
}
