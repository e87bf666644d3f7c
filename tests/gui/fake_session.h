// SPDX-License-Identifier: BSD-3-Clause
// A stand-in Session for the window's tests, used only here: one analytic rod per case, a linear
// mass-spring-damper J q'' = -k q - b_eff q' + A sin(2 pi f_n t) stepped by semi-implicit Euler, with
// PHD's damping taken as the viscous b_eff = 2 sqrt(kJ) beta/pi (so eq. 14 at resonance gives beta/pi)
// and PD's as b. The scene is a pedestal and a rod (boxes) per case. It exists so the GUI can be tested
// against the Session interface before the real rod session is merged; the app never ships it.
#pragma once

#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/session.h"
#include "render/palette.h"
#include "physics/errors.h"

namespace phd::test {

inline const exp::KeyTable& fake_keys() {
  using exp::KeySpec;
  using exp::KeyType;
  static const exp::KeyTable table(
      "fake_rod",
      {
          KeySpec{.key = "sim.dt_s", .type = KeyType::kNumber, .def = 0.001, .min = 1e-5, .max = 0.01, .unit = "s",
                  .description = "time step (fixed once the session runs)"},
          KeySpec{.key = "controller.<name>.k", .type = KeyType::kNumber, .def = 20.0, .min = 0.0, .max = 1e9,
                  .min_open = true, .unit = "N m/rad", .description = "stiffness"},
          KeySpec{.key = "controller.<name>.beta", .type = KeyType::kNumber, .def = 0.3, .min = 0.0, .max = 1.0,
                  .unit = "", .description = "hysteretic damping, zeta = beta/pi"},
          KeySpec{.key = "controller.<name>.b", .type = KeyType::kNumber, .def = 0.2, .min = 0.0, .max = 100.0,
                  .unit = "N m s/rad", .description = "viscous damping"},
          KeySpec{.key = "robot.tip_mass_kg", .type = KeyType::kNumber, .def = 0.66, .min = 0.1, .max = 10.0,
                  .unit = "kg", .description = "tip mass of every case"},
          KeySpec{.key = "excitation.amplitude_Nm", .type = KeyType::kNumber, .def = 0.3, .min = 0.0, .max = 50.0,
                  .unit = "N m", .description = "sine torque at the natural frequency"},
      });
  return table;
}

class FakeRodSession final : public exp::Session {
 public:
  FakeRodSession() {
    names_ = {"phd_m0.66kg", "pd_m0.66kg"};
    channels_ = {"q_rad", "q_des_rad", "tau_controller_Nm", "J_kgm2"};
    reset();
  }
  const std::string& kind() const override { return kind_; }
  const exp::KeyTable& keys() const override { return fake_keys(); }
  int num_cases() const override { return 2; }
  const std::string& case_name(int c) const override { return names_[c]; }
  Eigen::Vector4d case_rgba(int c) const override { return render::case_rgba(static_cast<std::size_t>(c)); }
  double dt_s() const override { return dt_s_; }
  std::int64_t total_ticks() const override { return 600000; }
  std::int64_t tick() const override { return tick_; }
  double time_s() const override { return tick_ * dt_s_; }
  void step(std::int64_t n) override {
    for (std::int64_t i = 0; i < n; ++i) {
      for (int c = 0; c < 2; ++c) step_case(c);
      ++tick_;
    }
  }
  void reset() override {
    tick_ = 0;
    for (auto& s : state_) s = {0.0, 0.0, 0.0};
    for (int c = 0; c < 2; ++c) samples_[c] = {0.0, 0.0, 0.0, inertia()};
  }
  const std::vector<std::string>& channels() const override { return channels_; }
  std::span<const double> sample(int c) const override { return samples_[c]; }
  void set(const std::string& key, const std::string& value) override {
    const exp::KeySpec* spec = keys().find(key);
    const bool known = spec && (key.rfind("controller.", 0) != 0 || key.rfind("controller.phd.", 0) == 0 ||
                                key.rfind("controller.pd.", 0) == 0);
    if (!known) throw InputError("--set " + key + ": unknown key");
    if (key == "sim.dt_s") throw InputError(key + ": cannot change while running; reset with the new value");
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0') throw InputError(key + ": expected a number, got '" + value + "'");
    if (const std::string why = spec->check(v); !why.empty()) throw InputError(key + ": expected " + why + ", got " + value);
    if (key == "controller.phd.k") k_[0] = v;
    else if (key == "controller.pd.k") k_[1] = v;
    else if (key == "controller.phd.beta") beta_ = v;
    else if (key == "controller.pd.b") b_ = v;
    else if (key == "robot.tip_mass_kg") mass_kg_ = v;
    else if (key == "excitation.amplitude_Nm") amplitude_Nm_ = v;
    else throw InputError(key + ": not used by this experiment");
  }
  std::string resolved_toml() const override {
    std::ostringstream s;
    s.precision(17);
    s << "name = \"fake\"\nkind = \"rod\"\n[sim]\ndt_s = " << dt_s_ << "\n[robot]\ntip_mass_kg = " << mass_kg_
      << "\n[excitation]\namplitude_Nm = " << amplitude_Nm_ << "\n[controller.phd]\nk = " << k_[0]
      << "\nbeta = " << beta_ << "\n[controller.pd]\nk = " << k_[1] << "\nb = " << b_ << "\n";
    return s.str();
  }
  render::Scene scene() const override {
    render::Scene sc;
    for (int c = 0; c < 2; ++c) {
      const double y = c == 0 ? -0.35 : 0.35;
      render::DrawItem pedestal;
      pedestal.world_from_shape.translation() = Eigen::Vector3d(0.0, y, 0.25);
      pedestal.scale = Eigen::Vector3d(0.08, 0.08, 0.5);
      pedestal.rgba = {0.4, 0.4, 0.45, 1.0};
      sc.items.push_back(pedestal);
      render::DrawItem rod;
      const Eigen::AngleAxisd rot(-state_[c][0], Eigen::Vector3d::UnitY());
      rod.world_from_shape = Eigen::Translation3d(0.0, y, 0.5) * rot * Eigen::Translation3d(0.25, 0.0, 0.0);
      rod.scale = Eigen::Vector3d(0.5, 0.03, 0.03);
      rod.rgba = c == 0 ? Eigen::Vector4d(0.84, 0.15, 0.16, 1.0) : Eigen::Vector4d(0.12, 0.47, 0.7, 1.0);
      sc.items.push_back(rod);
    }
    sc.camera.eye_m = {1.2, -1.6, 1.0};
    sc.camera.target_m = {0.2, 0.0, 0.45};
    return sc;
  }

 private:
  double inertia() const { return 0.0243 + mass_kg_ * 0.251; }  // kg m^2 about the joint
  void step_case(int c) {
    const double J = inertia(), k = k_[c];
    const double b = c == 0 ? 2.0 * std::sqrt(k * J) * beta_ / std::numbers::pi : b_;
    const double wn = std::sqrt(k / J), t = tick_ * dt_s_;
    auto& [q, qd, tau] = state_[c];
    tau = -k * q - b * qd;
    qd += dt_s_ * (tau + amplitude_Nm_ * std::sin(wn * t)) / J;
    q += dt_s_ * qd;
    samples_[c] = {q, 0.0, tau, J};
    if (!std::isfinite(q) || std::abs(q) > 1e3) {
      throw SimulationError("t = " + std::to_string(t + dt_s_) + " s, case " + names_[c] + ", joint rod_joint: diverged (|q| = " +
                            std::to_string(std::abs(q)) + " rad)");
    }
  }

  std::string kind_ = "rod";
  std::vector<std::string> names_, channels_;
  double dt_s_ = 0.001, mass_kg_ = 0.66, amplitude_Nm_ = 0.3, beta_ = 0.3, b_ = 0.2;
  double k_[2] = {20.0, 20.0};
  std::int64_t tick_ = 0;
  std::array<std::array<double, 3>, 2> state_{};
  std::array<std::array<double, 4>, 2> samples_{};
};

}  // namespace phd::test
