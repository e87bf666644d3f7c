// SPDX-License-Identifier: BSD-3-Clause
// The live inputs of a rod session (Session::input): what the desktop app's excitation buttons and a
// script's `input` steps start on a running case, on top of the experiment file.
//
//   impulse   a rectangular torque pulse of impulse_Nms over width_s, from now
//   step      q_des moves by step_rad from now (steps add up)
//   chirp     an exponential chirp (eq. 12) f0_hz -> f1_hz of amplitude_Nm over duration_s, from now
//   sine      amplitude_Nm sin(2 pi f_hz t) from now until stopped (phase kept when f changes)
//   stop      stops the file's excitation and any live chirp or sine
//   tip_mass  the case's tip mass [kg], the state kept (a per-case setting, kept by reset(); a set() at
//             t = 0 rebuilds the cases with the file's masses; not in resolved_toml(), but saved by
//             settings_toml() when every case of its mass index carries it)
// A live chirp or sine replaces the file's excitation and each other. The torque enters the case's
// tau_ext (channel tau_chirp_Nm) as the file's does, so it is drawn and recorded like any disturbance.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "experiments/session.h"
#include "experiments/signals.h"

namespace phd::exp {

// Every input a rod session takes, with its arguments' defaults and ranges.
std::span<const InputSpec> rod_inputs();

class RodLiveInputs {
 public:
  // Starts the event `name` (checked arguments, see check_input) at t_now_s with the case's dt_s.
  // "tip_mass" is not an event here (the session rebuilds the plant). Throws InputError for a chirp
  // whose band is empty or above the Nyquist frequency.
  void start(const std::string& name, const std::map<std::string, double>& args, double t_now_s, double dt_s);
  // The live torque at tick time t_s [N m]; advances the sine by dt_s. Called once per tick.
  double torque_Nm(double t_s, double dt_s);
  bool file_excitation() const { return file_excitation_; }   // the file's excitation still acts
  double q_des_offset_rad() const { return q_des_offset_rad_; }
  bool sine_on() const { return sine_on_; }
  bool chirp_on() const { return chirp_.has_value(); }

 private:
  bool file_excitation_ = true;
  double q_des_offset_rad_ = 0.0;
  std::vector<Pulse> pulses_;            // torque impulses [N m s] not yet over
  std::optional<Chirp> chirp_;           // [N m]
  bool sine_on_ = false;
  double sine_f_hz_ = 0.0, sine_amplitude_Nm_ = 0.0, sine_phase_rad_ = 0.0;
};

}  // namespace phd::exp
