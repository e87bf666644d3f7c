// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/rod_live_inputs.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "physics/errors.h"

namespace phd::exp {

std::span<const InputSpec> rod_inputs() {
  static const std::vector<InputSpec> specs{
      {.name = "impulse", .description = "a rectangular torque pulse on the joint, from now",
       .args = {{"impulse_Nms", 0.05, -100.0, 100.0, "torque impulse (the pulse's area) [N m s]"},
                {"width_s", 0.01, 1e-4, 1.0, "pulse width [s] (at least one tick)"}}},
      {.name = "step", .description = "a step of the set point q_des, from now (steps add up)",
       .args = {{"step_rad", 0.1, -1.0, 1.0, "step size [rad]"}}},
      {.name = "chirp", .description = "an exponential chirp torque (eq. 12) from now; replaces the running excitation",
       .args = {{"f0_hz", 0.05, 1e-3, 500.0, "start frequency [Hz]"},
                {"f1_hz", 5.0, 1e-3, 500.0, "end frequency [Hz] (above f0_hz)"},
                {"amplitude_Nm", 0.3, 0.0, 100.0, "torque amplitude [N m]"},
                {"duration_s", 60.0, 0.1, 36000.0, "sweep length [s]"}}},
      {.name = "sine", .description = "a sine torque from now until stopped; replaces the running excitation",
       .args = {{"f_hz", 1.0, 1e-3, 500.0, "frequency [Hz]"}, {"amplitude_Nm", 0.3, 0.0, 100.0, "torque amplitude [N m]"}}},
      {.name = "stop", .description = "stops the excitation: the file's, and any live chirp or sine", .args = {}},
      {.name = "tip_mass", .description = "the case's tip mass, changed in the running world (state kept)",
       .args = {{"tip_mass_kg", 0.66, 0.1, 10.0, "tip mass [kg]"}}, .per_case_setting = true},
  };
  return specs;
}

void RodLiveInputs::start(const std::string& name, const std::map<std::string, double>& args, double t_now_s,
                          double dt_s) {
  const double nyquist_hz = 0.5 / dt_s;
  auto below_nyquist = [&](const char* arg) {
    const double f = args.at(arg);
    if (f > nyquist_hz) {
      std::ostringstream o;
      o << "input '" << name << "': argument '" << arg << "' = " << f << ": expected at most the Nyquist frequency "
        << nyquist_hz << " Hz (0.5 / sim.dt_s)";
      throw InputError(o.str());
    }
    return f;
  };
  if (name == "impulse") {
    const double width_s = std::max(args.at("width_s"), dt_s);
    pulses_.push_back(Pulse{.impulse = args.at("impulse_Nms"), .start_s = t_now_s, .width_s = width_s});
  } else if (name == "step") {
    q_des_offset_rad_ += args.at("step_rad");
  } else if (name == "chirp") {
    Chirp c;
    c.f0_hz = below_nyquist("f0_hz");
    c.f1_hz = below_nyquist("f1_hz");
    if (!(c.f1_hz > c.f0_hz)) throw InputError("input 'chirp': argument 'f1_hz': expected a frequency above f0_hz");
    c.amplitude = args.at("amplitude_Nm");
    c.duration_s = args.at("duration_s");
    c.start_s = t_now_s;
    chirp_ = c;
    sine_on_ = false;
    file_excitation_ = false;
  } else if (name == "sine") {
    sine_f_hz_ = below_nyquist("f_hz");
    sine_amplitude_Nm_ = args.at("amplitude_Nm");
    if (!sine_on_) sine_phase_rad_ = 0.0;
    sine_on_ = true;
    chirp_.reset();
    file_excitation_ = false;
  } else if (name == "stop") {
    chirp_.reset();
    sine_on_ = false;
    file_excitation_ = false;
  } else {
    throw InputError("input '" + name + "': not an excitation of the rod");
  }
}

double RodLiveInputs::torque_Nm(double t_s, double dt_s) {
  double tau = 0.0;
  for (const Pulse& p : pulses_) tau += p.value(t_s);
  std::erase_if(pulses_, [&](const Pulse& p) { return t_s >= p.start_s + p.width_s; });
  if (chirp_) {
    tau += chirp_->value(t_s);
    if (t_s - chirp_->start_s > chirp_->duration_s) chirp_.reset();
  }
  if (sine_on_) {
    tau += sine_amplitude_Nm_ * std::sin(sine_phase_rad_);
    sine_phase_rad_ = std::fmod(sine_phase_rad_ + 2.0 * M_PI * sine_f_hz_ * dt_s, 2.0 * M_PI);
  }
  return tau;
}

}  // namespace phd::exp
