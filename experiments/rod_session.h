// SPDX-License-Identifier: BSD-3-Clause
// The rod simulation as steppable objects.
//
// RodCaseSim is one case (one controller on one tip mass) lifted out of the batch loop: constructed
// once, step() computes one tick (1 kHz by default) and returns its sample, then advances the plant:
//   dq  = q_des - q_meas,  dqd = qd_des - qd_meas
//   tau_ctrl   = law(dq, dqd)                          PD, PHD (eq. 10), hyperbola (eq. 7), Reid (eq. 8)
//   tau_gcomp  = -tau_g,predicted(q_meas)              tip mass known up to a relative error (eq. 11)
//   tau_applied = clamp(tau_ctrl + tau_gcomp + tau_ext, +-torque_limit)
//   J qdd = tau_g(q) + tau_applied                     Bullet multibody, or the RK4 reference
// The batch runner is `while (!sim.done()) recorder.add(sim.step())` (rod_summary.h's RodRecorder).
//
// RodSession (experiments/session.h) steps every case of a file in lockstep, each with the seed the
// batch runner gives it, so its samples are those of timeseries.csv bit for bit. set(key, value) re-reads
// the file with the change through the same reader (rod_keys() checks it) and hands each case its new
// law and parameters before the next tick; a new robot.tip_masses_kg (same count) rebuilds a case's
// plant at its present state. sim.*, cases.*, output.*, seed, name, kind and robot.* but robot.tip_masses_kg
// change only at t = 0 (after reset()), when the cases are rebuilt. PD's b = "match" is identified when
// the cases are built (the target simulated and fitted as the batch does) and kept while running; a b
// set to "match" while running is identified then, with the parameters of that moment.
// A case that diverges throws SimulationError from step(); the cases before it have stepped that tick.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "controllers/signal_filters.h"
#include "experiments/experiment.h"
#include "experiments/rod_live_inputs.h"
#include "experiments/rod_spec.h"
#include "experiments/session.h"
#include "physics/single_dof.h"
#include "physics/world.h"

namespace phd::exp {

// One tick of one case, as timeseries.csv has it (columns kRodSampleChannels, in this order).
struct RodSample {
  double t_s = 0.0;
  double q_rad = 0.0, qd_rad_s = 0.0;               // true joint state
  double q_meas_rad = 0.0, qd_meas_rad_s = 0.0;     // through the sensor model and the velocity filter
  double q_des_rad = 0.0;
  double dq_rad = 0.0, dqd_rad_s = 0.0;             // q_des - q_meas, -qd_meas
  double tau_spring_Nm = 0.0, tau_damping_Nm = 0.0; // the law's parts (before the torque filter)
  double tau_controller_Nm = 0.0;                   // the law's torque (after the torque filter)
  double tau_gcomp_Nm = 0.0, tau_gravity_Nm = 0.0;  // compensation, and gravity's true torque at q
  double tau_ext_Nm = 0.0;                          // chirp or impulse
  double tau_applied_Nm = 0.0;                      // what the joint gets
  std::array<double, 15> values() const;            // in channel order
};
// The channel names (units in the names): "t_s", "q_rad", ..., "tau_chirp_Nm", "tau_applied_Nm".
const std::vector<std::string>& rod_sample_channels();

class RodCaseSim {
 public:
  // model: the rod with the case's tip mass. spec and c are copied.
  RodCaseSim(const RodSpec& spec, const RodCase& c, std::shared_ptr<const physics::RobotModel> model,
             std::uint64_t seed);
  RodCaseSim(const RodCaseSim&) = delete;
  RodCaseSim& operator=(const RodCaseSim&) = delete;

  std::int64_t tick() const { return tick_; }                 // ticks done
  std::int64_t steps() const { return steps_; }               // the run's ticks
  bool done() const { return tick_ >= steps_; }
  // Tick `tick()`: the sample from the state before it, then the plant advances one dt. Throws
  // SimulationError naming case, time and joint when the state has diverged.
  const RodSample& step();
  const RodSample& last() const { return sample_; }           // the latest tick's (zeros before the first)
  void reset();                                               // t = 0, state, filters and noise as at construction
  double inertia_kgm2() const { return truth_.inertia_kgm2; } // J about the joint (J_eff = s'Ms with followers), from the model
  double q_rad() const;                                       // the present state
  // Every DoF of the plant [model().num_dofs]: the joint and its <mimic> followers, as simulated.
  Eigen::VectorXd dof_positions_rad() const;
  const physics::RobotModel& model() const { return *model_; }
  const RodCase& rod_case() const { return case_; }

  // Changes that take effect from the next tick, the state kept.
  void set_law(const ctrl::JointImpedance& law) { case_.law = law; }
  // A law of the caller's own in place of the case's (the Python module's set_law): the controller torque
  // [N m] from dq [rad], dqd [rad/s] and the tick's time t [s]. Its sample has tau_controller (through the
  // torque filter when on) and NaN spring and damping parts. An empty function restores the case's law.
  // What the function throws leaves the tick undone (the plant has not advanced).
  using CustomLaw = std::function<double(double dq_rad, double dqd_rad_s, double t_s)>;
  void set_custom_law(CustomLaw law) { custom_law_ = std::move(law); }
  // Reference, excitation, compensation, sensor, filter, limit: of `spec` (same dt, duration, engine).
  // Changed sensor parameters restart the case's noise sequence; a filter switched on starts afresh.
  void set_spec(const RodSpec& spec);
  // A new tip mass: the plant is rebuilt on `model` (the same rod with the new mass) at the present
  // joint state; compensation and inertia follow it.
  void set_model(std::shared_ptr<const physics::RobotModel> model, double tip_mass_kg);

  // Live inputs (rod_live_inputs.h): excitations started between two ticks; cleared by reset().
  RodLiveInputs& live_inputs() { return live_; }
  // The mouse spring (session.h's LinkSpring) in the frame where the rig stands at world_from_root,
  // from the next tick until released (nullopt); cleared by reset(). Its joint torque
  // (J_point^T F, with m_eff = J / |dx/dq|^2 the inertia the point carries) enters tau_ext like any
  // disturbance. Throws InputError for a link the joint does not move.
  void hold_spring(const std::optional<LinkSpring>& spring, const Eigen::Isometry3d& world_from_root);
  const std::optional<LinkSpringState>& spring_state() const { return spring_state_; }

 private:
  double spring_torque_Nm(double q_rad, double qd_rad_s);
  void build_plant(double q_rad, double qd_rad_s);
  void start_signal_chain();
  void check_state(double t_s, double q, double qd) const;

  RodSpec spec_;
  RodCase case_;
  std::shared_ptr<const physics::RobotModel> model_;
  std::uint64_t seed_;
  std::int64_t steps_ = 0, tick_ = 0;
  int dof_ = 0;                            // the joint's DoF in the plant model (the others follow it)
  physics::SingleDofDynamics truth_, predicted_;
  std::optional<ctrl::SensorModel> q_sensor_, qd_sensor_;
  ctrl::SecondOrderLowPass vel_filter_, tau_filter_;
  std::unique_ptr<physics::World> world_;
  std::unique_ptr<physics::Rk4SingleDof> rk4_;
  Eigen::VectorXd qv_{1}, qdv_{1}, tauv_{1};
  RodSample sample_;
  CustomLaw custom_law_;
  RodLiveInputs live_;
  std::optional<LinkSpring> spring_;
  int spring_link_ = -1;
  Eigen::Isometry3d spring_root_ = Eigen::Isometry3d::Identity();
  std::optional<LinkSpringState> spring_state_;
  std::vector<Eigen::Isometry3d> spring_poses_;
};

// Case c of a rod session (open_session of a rod file) takes a law of the caller's own from the next
// tick (see RodCaseSim::set_custom_law); kept through reset() and set(). Throws InputError when the
// session is not a rod session or c is not one of its cases.
void set_rod_custom_law(Session& session, int c, RodCaseSim::CustomLaw law);

// The damping of PD cases with b = "match": each one's target case (its match_to at the first tip
// mass) simulated as the batch runner does and identified (FRF), PD's b fitted to it. Fills the laws of
// spec.cases in place. seed: the run's (case i gets seed * 1000 + i).
void resolve_matched_damping(RodSpec& spec, std::uint64_t seed);

// A session over every case of a rod file (path: resolved, see resolve_experiment) with the options'
// overrides and seed. Throws InputError for bad input before any case is built.
std::unique_ptr<Session> open_rod_session(const std::string& path, const RunOptions& options);

}  // namespace phd::exp
