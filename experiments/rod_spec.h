// SPDX-License-Identifier: BSD-3-Clause
// The rod experiment file read into a RodSpec (section III): every key through rod_keys(), mode
// strings as enums. Cases are controllers x tip masses.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "controllers/joint_impedance.h"
#include "controllers/signal_filters.h"
#include "experiments/config.h"
#include "experiments/row_stream.h"
#include "experiments/signals.h"
#include "physics/robot_model.h"

namespace phd::exp {

enum class RodEngine { kBullet, kRk4 };                // Bullet multibody, or the RK4 reference integrator
enum class RodReference { kConstant, kStep };          // reference.type
enum class RodExcitation { kChirp, kImpulse, kNone };  // excitation.type
const char* to_string(RodExcitation e);                // "chirp", "impulse", "none"

struct RodCase {
  std::string name;                 // e.g. "phd_m0.66kg"
  std::string controller;           // the controller table's name in the file
  ctrl::JointImpedance law;
  double tip_mass_kg = 0.66;
  bool match_pd_damping = false;    // PD b tuned to the FRF of `match_to` at the first tip mass
  std::string match_to;
};

struct RodSpec {
  // [sim]
  double dt_s = 1e-3;
  double duration_s = 60.0;
  double gravity_mps2 = 9.81;
  RodEngine engine = RodEngine::kBullet;
  // [robot]
  std::string urdf_path;
  std::string tip_link = "tip";
  std::string joint;                                    // the moving joint (robot.joint, or the only one)
  std::map<std::string, double> locked_positions_rad;   // every other moving joint's position [rad or m]
  bool repair_inertia = false;                          // robot.repair_inertia
  std::vector<std::string> package_path;                // robot.package_path
  std::vector<std::string> data_roots;                  // mesh lookup after the URDF's folder
  // [reference]
  RodReference reference = RodReference::kConstant;
  double q_des_rad = 0.0;
  double step_rad = 0.1;
  double step_time_s = 0.5;
  // [excitation]
  RodExcitation excitation = RodExcitation::kChirp;
  Chirp chirp;
  Pulse pulse;                          // torque impulse [N m s]
  // [gravity_compensation]
  bool gravity_compensation = true;
  double gcomp_mass_error = 0.0;        // relative error of the predicted tip mass
  // [sensor], [filter], [actuator]
  ctrl::SensorParams q_sensor, qd_sensor;
  bool filter_velocity = false, filter_torque = false;
  ctrl::LowPassParams filter;
  double torque_limit_Nm = 0.0;         // 0: unlimited
  // [analysis]
  double fit_f_lo_hz = 0.1, fit_f_hi_hz = 4.0;
  double loop_band = 0.15;              // cycles within +-15 % of the resonance enter zeta_loop
  std::vector<double> loop_frequencies_hz{0.2, 4.0};  // extra single loops written (Fig. 6 d, f)
  // [output]
  bool write_timeseries = true;
  TimeseriesFormat timeseries_format = TimeseriesFormat::kCsv;
  int decimate = 1;

  std::vector<RodCase> cases;
};

// Reads every rod key of the experiment file through rod_keys() (the unknown-key check is the caller's).
RodSpec read_rod_spec(Config& config);

// The number of simulated samples (ticks) of a case: duration / dt, in 64 bits (dt 1e-6 s over 3000 s is
// 3e9, beyond int).
std::int64_t rod_steps(const RodSpec& spec);
// The time of sample i [s]: i / rate when the rate is a whole number of hertz (the nearest double to the
// true time, which prints short), else i dt. The same for every case and engine.
double rod_sample_time(const RodSpec& spec, std::int64_t i);

// The rod model with the given tip mass [kg]: the URDF with every joint but spec.joint locked at
// spec.locked_positions_rad; meshes are read only when it is drawn.
std::shared_ptr<const physics::RobotModel> load_rod_model(const RodSpec& spec, double tip_mass_kg,
                                                          bool load_meshes = false);

}  // namespace phd::exp
