// SPDX-License-Identifier: BSD-3-Clause
// Analysis of recorded signals: FRF, the eq. 13 fit, the eq. 14 loop energy, step/impulse metrics.
//
//   FRF:        H(f) = Y(f)/U(f), ratio of the DFTs of the whole records (a chirp that starts and ends at
//               rest needs no window), kept on the bins inside [f_lo, f_hi].
//   Eq. 13:     H(w) = 1/(k - J w^2 + j(b w + h)),  zeta = b/(2 sqrt(kJ)) + h/(2k)
//               (linear least squares on 1/H weighted by |H|^2, then Levenberg-Marquardt on log H, each
//               bin weighted by 1/f so every decade counts the same).
//   Eq. 14:     per cycle, E = loop area of tau over displacement, zeta = E/(2 pi k q_m^2).
#pragma once

#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "experiments/signals.h"

namespace phd::exp {

struct Frf {
  std::vector<double> f_hz;                    // [bins]
  std::vector<std::complex<double>> h;         // [bins] output/input (rad per N m for the rod)
  double resolution_hz = 0.0;                  // 1 / record length
  double f_lo_hz = 0.0, f_hi_hz = 0.0;         // band kept
};

// input, output: [n] samples at dt. Throws std::invalid_argument on size mismatch or an empty band.
Frf compute_frf(const std::vector<double>& input, const std::vector<double>& output, double dt_s, double f_lo_hz,
                double f_hi_hz);

struct ComplexStiffnessFit {
  double k = 0.0;      // N m/rad
  double J = 0.0;      // kg m^2
  double b = 0.0;      // N m s/rad
  double h = 0.0;      // N m/rad (hysteretic)
  double zeta_msd() const;        // b / (2 sqrt(kJ))
  double zeta_hysteretic() const; // h / (2k)
  double zeta() const { return zeta_msd() + zeta_hysteretic(); }
  double natural_frequency_hz() const;  // sqrt(k/J) / 2 pi
  double rms_log_error = 0.0;     // RMS of |log H_model - log H| over the fitted bins
  int bins = 0;
  std::complex<double> model(double f_hz) const;
};

ComplexStiffnessFit fit_complex_stiffness(const Frf& frf, double f_lo_hz, double f_hi_hz);

// PD "synced" to a measured FRF: the b for which |1/(k - J w^2 + j b w)| best matches |H| in log
// magnitude over [f_lo, f_hi] (1/f weights), J and k known.
double match_pd_damping(const Frf& target, double k_Nm_per_rad, double J_kgm2, double f_lo_hz, double f_hi_hz);

struct LoopCycle {
  std::int64_t begin = 0, end = 0; // sample indices [begin, end) (64 bits: long runs pass 2^31 samples)
  double f_hz = 0.0;               // excitation frequency at the cycle's centre
  double energy_J = 0.0;           // dissipated: loop integral of tau d(displacement), spring part closed
  // q_m = sqrt(2) * RMS of the displacement over the cycle: the peak of a steady sinusoid, and the
  // energy-equivalent amplitude when a sweep makes the amplitude grow or decay within the cycle.
  double amplitude_rad = 0.0;
  double zeta = 0.0;               // E / (2 pi k q_m^2)
};

// Cycles of a chirp response: one per 2 pi of the chirp phase. tau: the controller torque [N m];
// disp: the displacement it acts on (q_des - q) [rad]; k: the controller's stiffness, used for the
// zeta and to remove the stored elastic energy k (x_end^2 - x_begin^2)/2 of an unclosed loop.
std::vector<LoopCycle> chirp_cycles(const Chirp& chirp, double dt_s, const std::vector<double>& disp_rad,
                                    const std::vector<double>& tau_Nm, double k_Nm_per_rad);

// Cycles of the response itself: from one upward zero crossing of the displacement (about its mean)
// to the next, with hysteresis (the signal must dip below -min_swing in between, which rejects noise).
// f_hz is the cycle's own frequency, 1/period, so a loop "at resonance" is one the system really made at
// its natural frequency, even while a fast sweep has already moved the excitation on.
std::vector<LoopCycle> response_cycles(double dt_s, const std::vector<double>& disp_rad,
                                       const std::vector<double>& tau_Nm, double k_Nm_per_rad, double min_swing_rad);

// Mean zeta of the cycles at resonance: frequency within +-rel_band of f_res and amplitude at least
// min_relative_amplitude of the largest cycle (the loops where torque and displacement peak, eq. 14;
// smaller ones after the passage are beats of ringing and forced response). NaN when none.
double loop_zeta(const std::vector<LoopCycle>& cycles, double f_res_hz, double rel_band,
                 double min_relative_amplitude = 0.5, int* used = nullptr);

struct StepMetrics {
  double overshoot_pct = 0.0;      // 100 (peak - target)/(target - initial), beyond the target
  double rise_time_s = 0.0;        // 10 % to 90 %
  double settling_time_s = 0.0;    // last entry into +-settle_band of the step, after the step time
  double peak_time_s = 0.0;        // after the step time
  double final_error = 0.0;        // target - last sample
};

// y: [n] at dt; the step goes from y_initial to y_target at t_step_s.
StepMetrics step_metrics(const std::vector<double>& y, double dt_s, double t_step_s, double y_initial, double y_target,
                         double settle_band = 0.02);

struct ImpulseMetrics {
  double peak = 0.0;               // largest excursion from the baseline (signed)
  double peak_time_s = 0.0;
  double overshoot = 0.0;          // largest excursion past the baseline on the opposite side, / |peak|
  double settling_time_s = 0.0;    // after which |y - baseline| < settle_band |peak|
};

ImpulseMetrics impulse_metrics(const std::vector<double>& y, double dt_s, double t_start_s, double baseline,
                               double settle_band = 0.05);

}  // namespace phd::exp
