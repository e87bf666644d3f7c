// The 1-DoF rod experiments (section III): chirp identification (Fig. 5), step and impulse responses,
// hardware-like conditions (Fig. 6). Cases are controllers x tip masses.
//
// Per tick (1 kHz), with q measured through the sensor model and optional filters:
//   dq  = q_des - q_meas,  dqd = qd_des - qd_meas
//   tau_ctrl   = law(dq, dqd)                          PD, PHD (eq. 10), hyperbola (eq. 7), Reid (eq. 8)
//   tau_gcomp  = -tau_g,predicted(q_meas)              tip mass known up to a relative error (eq. 11)
//   tau_applied = clamp(tau_ctrl + tau_gcomp + tau_chirp, +-torque_limit)
//   J qdd = tau_g(q) + tau_applied                     Bullet multibody, or the RK4 reference
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "controllers/joint_impedance.h"
#include "controllers/signal_filters.h"
#include "experiments/analysis.h"
#include "experiments/config.h"
#include "experiments/experiment.h"
#include "experiments/signals.h"
#include "physics/robot_model.h"

namespace phd::exp {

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
  std::string engine = "bullet";    // "bullet" or "rk4" (reference integrator)
  // [robot]
  std::string urdf_path;
  std::string tip_link = "tip";
  // [reference]
  std::string reference = "constant";  // "constant" or "step"
  double q_des_rad = 0.0;
  double step_rad = 0.1;
  double step_time_s = 0.5;
  // [excitation]
  std::string excitation = "chirp";    // "chirp", "impulse" or "none"
  Chirp chirp;
  Pulse pulse;                          // torque impulse [N m s]
  // [gravity_compensation]
  bool gravity_compensation = true;
  double gcomp_mass_error = 0.0;        // relative error of the predicted tip mass
  // [sensor], [filter], [actuator]
  ctrl::SensorParams q_sensor, qd_sensor;
  double q_quantum_rad = 0.0;
  bool filter_velocity = false, filter_torque = false;
  ctrl::LowPassParams filter;
  double torque_limit_Nm = 0.0;         // 0: unlimited
  // [analysis]
  double fit_f_lo_hz = 0.1, fit_f_hi_hz = 4.0;
  double loop_band = 0.15;              // cycles within +-15 % of the resonance enter zeta_loop
  std::vector<double> loop_frequencies_hz{0.2, 4.0};  // extra single loops written (Fig. 6 d, f)
  // [output]
  bool write_timeseries = true;
  int decimate = 1;

  std::vector<RodCase> cases;
};

// Reads every rod key of the experiment file (and fails on any it does not know).
RodSpec read_rod_spec(Config& config);

// The recorded signals of one case, each [steps].
struct RodTrace {
  std::vector<double> t_s, q_rad, qd_rad_s, q_meas_rad, qd_meas_rad_s, q_des_rad, dq_rad, dqd_rad_s;
  std::vector<double> tau_spring_Nm, tau_damping_Nm, tau_controller_Nm, tau_gcomp_Nm, tau_gravity_Nm,
      tau_chirp_Nm, tau_applied_Nm;
  double inertia_kgm2 = 0.0;            // J about the joint, from the model
};

// A simulated and analysed case.
struct RodCaseResult {
  RodTrace trace;
  std::optional<Frf> frf;                     // chirp runs
  std::optional<ComplexStiffnessFit> fit;     // chirp runs
  std::vector<LoopCycle> cycles;              // chirp cycles (one per 2 pi of chirp phase)
  double zeta_loop = std::numeric_limits<double>::quiet_NaN();
  int loop_cycles_used = 0;
};

// Simulates one case. model: the rod with its tip mass set. Throws SimulationError on divergence.
RodTrace simulate_rod_case(const RodSpec& spec, const RodCase& c, std::shared_ptr<const physics::RobotModel> model,
                           std::uint64_t seed);

// The rod model with the given tip mass [kg].
std::shared_ptr<const physics::RobotModel> load_rod_model(const RodSpec& spec, double tip_mass_kg);

void run_rod_experiment(RunContext& ctx);

}  // namespace phd::exp
