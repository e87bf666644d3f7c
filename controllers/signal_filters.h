// SPDX-License-Identifier: BSD-3-Clause
// Signal conditioning between the plant and a controller: a second-order low-pass filter and a
// sensor model (Gaussian noise with a seed, quantisation). Both are small value types with explicit state.
//
//   Low-pass:  H(s) = wc^2 / (s^2 + 2*zeta*wc*s + wc^2), discretised with the bilinear (Tustin)
//              transform with pre-warping at wc, so the -3 dB point (zeta = 1/sqrt(2)) sits exactly at wc.
//   Sensor:    y = quantum * round((x + N(0, sigma^2)) / quantum)    (quantum = 0: no quantisation)
#pragma once

#include <cstdint>
#include <random>

namespace phd::ctrl {

struct LowPassParams {
  double cutoff_rad_s = 120.0;   // wc; section III-B uses 120 rad/s
  double damping = 0.7071067811865476;  // zeta of the filter poles (Butterworth)
  void validate(double dt_s) const;     // throws std::invalid_argument naming the field
};

// Direct-form-II-transposed biquad. Starts "at rest at the first sample" to avoid a start-up transient.
class SecondOrderLowPass {
 public:
  SecondOrderLowPass() = default;
  SecondOrderLowPass(const LowPassParams& params, double dt_s);
  double step(double x);
  void reset() { primed_ = false; }

 private:
  double b0_ = 1, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0;  // normalised coefficients (a0 = 1)
  double z1_ = 0, z2_ = 0;                           // state
  bool primed_ = false;
};

struct SensorParams {
  double noise_std = 0.0;        // standard deviation of additive Gaussian noise, in the signal's unit
  double quantum = 0.0;          // quantisation step in the signal's unit (0: none), e.g. encoder resolution
  void validate() const;
};

// Deterministic for a given seed on one machine (std::mt19937_64 plus a Box-Muller transform of our own,
// so the sequence does not depend on the standard library's normal_distribution).
class SensorModel {
 public:
  SensorModel(const SensorParams& params, std::uint64_t seed);
  double measure(double true_value);

 private:
  double gaussian();
  SensorParams params_;
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace phd::ctrl
