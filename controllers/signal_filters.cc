// SPDX-License-Identifier: BSD-3-Clause
#include "controllers/signal_filters.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace phd::ctrl {

void LowPassParams::validate(double dt_s) const {
  if (!(std::isfinite(cutoff_rad_s) && cutoff_rad_s > 0.0)) {
    throw std::invalid_argument("cutoff_rad_s: expected a number > 0, got " + std::to_string(cutoff_rad_s));
  }
  if (!(cutoff_rad_s * dt_s < M_PI)) {
    throw std::invalid_argument("cutoff_rad_s: expected below the Nyquist frequency pi/dt = " +
                                std::to_string(M_PI / dt_s) + " rad/s, got " + std::to_string(cutoff_rad_s));
  }
  if (!(std::isfinite(damping) && damping > 0.0)) {
    throw std::invalid_argument("damping: expected a number > 0, got " + std::to_string(damping));
  }
}

SecondOrderLowPass::SecondOrderLowPass(const LowPassParams& p, double dt_s) {
  p.validate(dt_s);
  // Pre-warped bilinear transform: s = K (1 - z^-1)/(1 + z^-1), K = wc / tan(wc*dt/2).
  const double wc = p.cutoff_rad_s;
  const double K = wc / std::tan(wc * dt_s / 2.0);
  const double K2 = K * K, w2 = wc * wc, two_zw = 2.0 * p.damping * wc;
  const double a0 = K2 + two_zw * K + w2;
  b0_ = w2 / a0;
  b1_ = 2.0 * w2 / a0;
  b2_ = w2 / a0;
  a1_ = 2.0 * (w2 - K2) / a0;
  a2_ = (K2 - two_zw * K + w2) / a0;
}

double SecondOrderLowPass::step(double x) {
  if (!primed_) {
    // Steady state for a constant input x: y = x (unit DC gain).
    z1_ = x * (1.0 - b0_);
    z2_ = x * (b2_ - a2_);
    primed_ = true;
  }
  const double y = b0_ * x + z1_;
  z1_ = b1_ * x - a1_ * y + z2_;
  z2_ = b2_ * x - a2_ * y;
  return y;
}

void SensorParams::validate() const {
  if (!(std::isfinite(noise_std) && noise_std >= 0.0)) {
    throw std::invalid_argument("noise_std: expected a number >= 0, got " + std::to_string(noise_std));
  }
  if (!(std::isfinite(quantum) && quantum >= 0.0)) {
    throw std::invalid_argument("quantum: expected a number >= 0, got " + std::to_string(quantum));
  }
}

SensorModel::SensorModel(const SensorParams& params, std::uint64_t seed) : params_(params), rng_(seed) {
  params_.validate();
}

double SensorModel::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // 53-bit uniforms in (0, 1].
  const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * M_PI * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * M_PI * u2);
}

double SensorModel::measure(double x) {
  double y = x;
  if (params_.noise_std > 0.0) y += params_.noise_std * gaussian();
  if (params_.quantum > 0.0) y = params_.quantum * std::round(y / params_.quantum);
  return y;
}

}  // namespace phd::ctrl
