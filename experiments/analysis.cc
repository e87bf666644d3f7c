// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/analysis.h"

#include <fftw3.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <tuple>

namespace phd::exp {
namespace {

using cd = std::complex<double>;

// FFTW_ESTIMATE: the plan (and so every bit of the result) does not depend on timing measurements.
// Plans are made once per length and alignment class of the arrays (what FFTW's choice depends on) and
// reused: planning a 60 000-point transform cost about twice as much as running it. The last kKeptPlans
// stay; one evicted while another thread runs it is destroyed when that thread lets it go. Planning and
// destroying are not thread-safe in FFTW (hence the lock); executing a plan on new arrays of its
// alignment class (fftw_execute_dft_r2c) is.
constexpr std::size_t kKeptPlans = 8;
std::recursive_mutex fftw_planner;  // recursive: an eviction under the lock may run the deleter

std::shared_ptr<fftw_plan_s> r2c_plan(int n, double* in, fftw_complex* out) {
  // Never destroyed (nor are the plans it holds at exit): a thread still in real_dft while the process
  // exits, such as a Python daemon thread, must not find it gone.
  static auto& plans = *new std::map<std::tuple<int, int, int>, std::pair<std::shared_ptr<fftw_plan_s>, std::uint64_t>>;
  static std::uint64_t uses = 0;
  std::lock_guard<std::recursive_mutex> lock(fftw_planner);
  const auto key = std::make_tuple(n, fftw_alignment_of(in), fftw_alignment_of(reinterpret_cast<double*>(out)));
  auto it = plans.find(key);
  if (it == plans.end()) {
    if (plans.size() >= kKeptPlans) {
      plans.erase(std::min_element(plans.begin(), plans.end(),
                                   [](const auto& a, const auto& b) { return a.second.second < b.second.second; }));
    }
    std::shared_ptr<fftw_plan_s> plan(fftw_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE), [](fftw_plan p) {
      std::lock_guard<std::recursive_mutex> destroy_lock(fftw_planner);
      fftw_destroy_plan(p);
    });
    it = plans.emplace(key, std::make_pair(std::move(plan), std::uint64_t{0})).first;
  }
  it->second.second = ++uses;
  return it->second.first;
}

std::vector<cd> real_dft(const std::vector<double>& x) {
  const int n = static_cast<int>(x.size());
  std::vector<double> in(x);  // FFTW's interface takes a non-const input
  std::vector<cd> out(n / 2 + 1);
  fftw_complex* o = reinterpret_cast<fftw_complex*>(out.data());
  const std::shared_ptr<fftw_plan_s> plan = r2c_plan(n, in.data(), o);
  fftw_execute_dft_r2c(plan.get(), in.data(), o);
  return out;
}

}  // namespace

Frf compute_frf(const std::vector<double>& input, const std::vector<double>& output, double dt, double f_lo,
                double f_hi) {
  if (input.size() != output.size() || input.size() < 16) {
    throw std::invalid_argument("compute_frf: input and output must have the same length (>= 16)");
  }
  if (!(f_lo >= 0.0 && f_hi > f_lo)) throw std::invalid_argument("compute_frf: expected 0 <= f_lo < f_hi");
  const std::vector<cd> U = real_dft(input), Y = real_dft(output);
  Frf frf;
  const double n = static_cast<double>(input.size());
  frf.resolution_hz = 1.0 / (n * dt);
  frf.f_lo_hz = f_lo;
  frf.f_hi_hz = f_hi;
  for (size_t k = 1; k < U.size(); ++k) {
    const double f = static_cast<double>(k) * frf.resolution_hz;
    if (f < f_lo || f > f_hi || std::abs(U[k]) == 0.0) continue;
    frf.f_hz.push_back(f);
    frf.h.push_back(Y[k] / U[k]);
  }
  if (frf.f_hz.empty()) throw std::invalid_argument("compute_frf: no frequency bin inside the band");
  return frf;
}

double ComplexStiffnessFit::zeta_msd() const { return b / (2.0 * std::sqrt(k * J)); }
double ComplexStiffnessFit::zeta_hysteretic() const { return h / (2.0 * k); }
double ComplexStiffnessFit::natural_frequency_hz() const { return std::sqrt(k / J) / (2.0 * M_PI); }
std::complex<double> ComplexStiffnessFit::model(double f_hz) const {
  const double w = 2.0 * M_PI * f_hz;
  return 1.0 / cd(k - J * w * w, b * w + h);
}

ComplexStiffnessFit fit_complex_stiffness(const Frf& frf, double f_lo, double f_hi) {
  std::vector<int> bins;
  for (size_t i = 0; i < frf.f_hz.size(); ++i) {
    if (frf.f_hz[i] >= f_lo && frf.f_hz[i] <= f_hi) bins.push_back(static_cast<int>(i));
  }
  if (bins.size() < 8) throw std::invalid_argument("fit_complex_stiffness: fewer than 8 bins in the fit band");

  // 1. Linear least squares on 1/H = (k - J w^2) + j (b w + h), weights |H|^2 / f.
  Eigen::Matrix2d Ar = Eigen::Matrix2d::Zero(), Ai = Eigen::Matrix2d::Zero();
  Eigen::Vector2d br = Eigen::Vector2d::Zero(), bi = Eigen::Vector2d::Zero();
  for (int i : bins) {
    const double f = frf.f_hz[i], w = 2.0 * M_PI * f;
    const cd inv = 1.0 / frf.h[i];
    const double wt = std::norm(frf.h[i]) / f;
    const Eigen::Vector2d pr(1.0, -w * w), pi(w, 1.0);
    Ar += wt * pr * pr.transpose();
    br += wt * pr * inv.real();
    Ai += wt * pi * pi.transpose();
    bi += wt * pi * inv.imag();
  }
  const Eigen::Vector2d kr = Ar.ldlt().solve(br), bh = Ai.ldlt().solve(bi);
  Eigen::Vector4d p(kr(0), kr(1), bh(0), bh(1));  // k, J, b, h

  // 2. Levenberg-Marquardt on r = sqrt(1/f) * log(H_model / H) (real and imaginary parts).
  const int m = static_cast<int>(bins.size());
  auto residuals = [&](const Eigen::Vector4d& q, Eigen::VectorXd& r, Eigen::MatrixXd* jac) {
    r.resize(2 * m);
    if (jac) jac->resize(2 * m, 4);
    for (int j = 0; j < m; ++j) {
      const int i = bins[j];
      const double f = frf.f_hz[i], w = 2.0 * M_PI * f, s = std::sqrt(1.0 / f);
      const cd D(q(0) - q(1) * w * w, q(2) * w + q(3));
      const cd e = -std::log(D * frf.h[i]);
      r(2 * j) = s * e.real();
      r(2 * j + 1) = s * e.imag();
      if (jac) {
        const cd dD[4] = {cd(1, 0), cd(-w * w, 0), cd(0, w), cd(0, 1)};
        for (int c = 0; c < 4; ++c) {
          const cd d = -dD[c] / D;
          (*jac)(2 * j, c) = s * d.real();
          (*jac)(2 * j + 1, c) = s * d.imag();
        }
      }
    }
  };
  Eigen::VectorXd r, r_new;
  Eigen::MatrixXd jac;
  residuals(p, r, &jac);
  double cost = r.squaredNorm(), lambda = 1e-3;
  for (int it = 0; it < 100; ++it) {
    const Eigen::Matrix4d JtJ = jac.transpose() * jac;
    const Eigen::Vector4d g = jac.transpose() * r;
    Eigen::Matrix4d A = JtJ;
    A.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-300);
    const Eigen::Vector4d step = -A.ldlt().solve(g);
    const Eigen::Vector4d trial = p + step;
    residuals(trial, r_new, nullptr);
    const double new_cost = r_new.squaredNorm();
    if (std::isfinite(new_cost) && new_cost < cost) {
      const double rel = (cost - new_cost) / std::max(cost, 1e-300);
      p = trial;
      cost = new_cost;
      residuals(p, r, &jac);
      lambda = std::max(lambda / 3.0, 1e-12);
      if (rel < 1e-12) break;
    } else {
      lambda *= 4.0;
      if (lambda > 1e12) break;
    }
  }
  ComplexStiffnessFit fit;
  fit.k = p(0);
  fit.J = p(1);
  fit.b = p(2);
  fit.h = p(3);
  fit.bins = m;
  // RMS of |log H_model - log H| (unweighted), for reporting fit quality.
  double sum = 0.0;
  for (int i : bins) sum += std::norm(std::log(fit.model(frf.f_hz[i]) / frf.h[i]));
  fit.rms_log_error = std::sqrt(sum / m);
  return fit;
}

double match_pd_damping(const Frf& target, double k, double J, double f_lo, double f_hi) {
  auto cost = [&](double log_b) {
    const double b = std::exp(log_b);
    double c = 0.0;
    for (size_t i = 0; i < target.f_hz.size(); ++i) {
      const double f = target.f_hz[i];
      if (f < f_lo || f > f_hi) continue;
      const double w = 2.0 * M_PI * f;
      const double model = -0.5 * std::log(std::pow(k - J * w * w, 2) + std::pow(b * w, 2));
      const double e = model - std::log(std::abs(target.h[i]));
      c += e * e / f;
    }
    return c;
  };
  // Golden-section search on log b over zeta in [1e-4, 5].
  const double b_crit = 2.0 * std::sqrt(k * J);
  double lo = std::log(1e-4 * b_crit), hi = std::log(5.0 * b_crit);
  const double gr = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
  double f1 = cost(x1), f2 = cost(x2);
  for (int it = 0; it < 200 && hi - lo > 1e-10; ++it) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - gr * (hi - lo);
      f1 = cost(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + gr * (hi - lo);
      f2 = cost(x2);
    }
  }
  return std::exp(0.5 * (lo + hi));
}

namespace {

// Energy (spring part closed), RMS-equivalent amplitude and zeta of samples [begin, end).
void fill_cycle(LoopCycle& c, const std::vector<double>& x, const std::vector<double>& tau, double k) {
  double e = 0.0, sum = 0.0, sum2 = 0.0;
  for (std::int64_t i = c.begin; i + 1 < c.end; ++i) {
    e += 0.5 * (tau[i] + tau[i + 1]) * (x[i + 1] - x[i]);
    sum += x[i];
    sum2 += x[i] * x[i];
  }
  e -= 0.5 * k * (x[c.end - 1] * x[c.end - 1] - x[c.begin] * x[c.begin]);
  c.energy_J = e;
  const double count = static_cast<double>(c.end - 1 - c.begin), mean = sum / count;
  c.amplitude_rad = std::sqrt(2.0 * std::max(0.0, sum2 / count - mean * mean));
  c.zeta = c.amplitude_rad > 0.0 ? e / (2.0 * M_PI * k * c.amplitude_rad * c.amplitude_rad) : 0.0;
}

}  // namespace

std::vector<LoopCycle> chirp_cycles(const Chirp& chirp, double dt, const std::vector<double>& x,
                                    const std::vector<double>& tau, double k) {
  if (x.size() != tau.size()) throw std::invalid_argument("chirp_cycles: size mismatch");
  std::vector<LoopCycle> out;
  const std::int64_t n = static_cast<std::int64_t>(x.size());
  for (std::int64_t m = 0;; ++m) {
    const double t0 = chirp.time_at_phase(2.0 * M_PI * static_cast<double>(m)),
                 t1 = chirp.time_at_phase(2.0 * M_PI * static_cast<double>(m + 1));
    if (t1 > chirp.start_s + chirp.duration_s) break;
    LoopCycle c;
    c.begin = std::llround(t0 / dt);
    c.end = std::llround(t1 / dt) + 1;
    if (c.end > n) break;
    if (c.end - c.begin < 8) continue;  // too few samples per cycle to integrate
    c.f_hz = chirp.frequency_hz(0.5 * (t0 + t1));
    fill_cycle(c, x, tau, k);
    out.push_back(c);
  }
  return out;
}

std::vector<LoopCycle> response_cycles(double dt, const std::vector<double>& x, const std::vector<double>& tau,
                                       double k, double min_swing) {
  if (x.size() != tau.size()) throw std::invalid_argument("response_cycles: size mismatch");
  const std::int64_t n = static_cast<std::int64_t>(x.size());
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(std::max<std::int64_t>(1, n));
  std::vector<std::int64_t> ups;
  bool armed = false;
  for (std::int64_t i = 1; i < n; ++i) {
    const double a = x[i - 1] - mean, b = x[i] - mean;
    if (b < -min_swing) armed = true;
    if (armed && a < 0.0 && b >= 0.0) {
      ups.push_back(i);
      armed = false;
    }
  }
  std::vector<LoopCycle> out;
  for (size_t m = 0; m + 1 < ups.size(); ++m) {
    LoopCycle c;
    c.begin = ups[m];
    c.end = ups[m + 1] + 1;
    if (c.end - c.begin < 8) continue;
    c.f_hz = 1.0 / (static_cast<double>(ups[m + 1] - ups[m]) * dt);
    fill_cycle(c, x, tau, k);
    out.push_back(c);
  }
  return out;
}

double loop_zeta(const std::vector<LoopCycle>& cycles, double f_res, double rel_band, double min_rel_amp, int* used) {
  double largest = 0.0;
  for (const LoopCycle& c : cycles) largest = std::max(largest, c.amplitude_rad);
  double sum = 0.0;
  int count = 0;
  for (const LoopCycle& c : cycles) {
    if (std::abs(c.f_hz - f_res) <= rel_band * f_res && c.amplitude_rad >= min_rel_amp * largest) {
      sum += c.zeta;
      ++count;
    }
  }
  if (used) *used = count;
  return count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
}

StepMetrics step_metrics(const std::vector<double>& y, double dt, double t_step, double y0, double y1,
                         double band) {
  StepMetrics m;
  const double span = y1 - y0;
  if (y.empty() || span == 0.0) return m;
  const std::int64_t n = static_cast<std::int64_t>(y.size());
  const std::int64_t i0 = std::clamp<std::int64_t>(std::llround(t_step / dt), 0, n - 1);
  double peak = 0.0;
  std::int64_t peak_i = i0, i10 = -1, i90 = -1, last_out = i0;
  for (std::int64_t i = i0; i < n; ++i) {
    const double s = (y[i] - y0) / span;  // normalised progress
    if (s > peak) {
      peak = s;
      peak_i = i;
    }
    if (i10 < 0 && s >= 0.1) i10 = i;
    if (i90 < 0 && s >= 0.9) i90 = i;
    if (std::abs(s - 1.0) > band) last_out = i;
  }
  m.overshoot_pct = std::max(0.0, 100.0 * (peak - 1.0));
  m.peak_time_s = static_cast<double>(peak_i - i0) * dt;
  m.rise_time_s = (i10 >= 0 && i90 >= 0) ? static_cast<double>(i90 - i10) * dt : std::numeric_limits<double>::quiet_NaN();
  m.settling_time_s =
      last_out + 1 < n ? static_cast<double>(last_out + 1 - i0) * dt : std::numeric_limits<double>::quiet_NaN();
  m.final_error = y1 - y.back();
  return m;
}

ImpulseMetrics impulse_metrics(const std::vector<double>& y, double dt, double t_start, double baseline,
                               double band) {
  ImpulseMetrics m;
  const std::int64_t n = static_cast<std::int64_t>(y.size());
  const std::int64_t i0 = std::clamp<std::int64_t>(std::llround(t_start / dt), 0, std::max<std::int64_t>(0, n - 1));
  std::int64_t peak_i = i0;
  for (std::int64_t i = i0; i < n; ++i) {
    if (std::abs(y[i] - baseline) > std::abs(m.peak)) {
      m.peak = y[i] - baseline;
      peak_i = i;
    }
  }
  m.peak_time_s = static_cast<double>(peak_i - i0) * dt;
  if (m.peak == 0.0) return m;
  const double sgn = m.peak > 0.0 ? 1.0 : -1.0;
  double opposite = 0.0;
  std::int64_t last_out = peak_i;
  for (std::int64_t i = peak_i; i < n; ++i) {
    opposite = std::max(opposite, -sgn * (y[i] - baseline));
    if (std::abs(y[i] - baseline) > band * std::abs(m.peak)) last_out = i;
  }
  m.overshoot = opposite / std::abs(m.peak);
  m.settling_time_s = static_cast<double>(last_out + 1 - i0) * dt;
  return m;
}

}  // namespace phd::exp
