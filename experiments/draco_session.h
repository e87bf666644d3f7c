// SPDX-License-Identifier: BSD-3-Clause
// DRACO cases as steppable objects.
//
// DracoCaseSim is the per-case loop of the batch runner lifted into an object: the Bullet World, the
// WBC's control model, the whole-body controller, the references, the contact anchors and the fall
// timers are members; construct once, step() one tick (1 kHz), done() after sim.duration_s or a fall.
// Each step returns the tick's DracoTick, which the batch runner hands to its recorder (metrics, CSV
// rows, analysis signals, poses: draco_summary.h) and DracoSession turns into channels.
//
// Per tick (as the batch runs always did): check the state, update the control model from the World,
// the disturbance (torso pitch pulse or vertical push through the true COM), WBC update, balance and
// fall checks, then torques and push to the World and one Bullet step (not after a fall).
//
// DracoSession implements experiments/session.h over every case of a file in lockstep; its channels
// are the columns of timeseries.csv plus the mouse spring's force perturb_force_{x,y,z}_N (world
// axes) and "fell" (units in the names). set() re-reads the file with the
// new value through draco_keys() and hands the changed parameters to each case before the next tick:
// robot.payloads_kg (the same count: each case's torso mass changes in its running World; the WBC's
// model stays nominal, as in the batch runs), controller.*, wbc.*, disturbance.*, fall.*, balance.*.
// Other keys (sim.*, the robot's URDF, link, stance and model, cases.*, analysis.*, output.*, render.*,
// the top-level keys) change only at tick 0 (just opened or reset): else InputError saying to reset.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "controllers/whole_body_controller.h"
#include "experiments/draco_spec.h"
#include "experiments/session.h"
#include "experiments/signals.h"
#include "physics/control_model.h"
#include "physics/world.h"

namespace phd::exp {

// One tick of one case (valid until the next step).
struct DracoTick {
  std::int64_t i = 0;                          // tick index
  double t_s = 0.0;
  const ctrl::FloatingBaseState* state = nullptr;  // the control model's state at the tick
  const ctrl::WbcOutput* out = nullptr;
  const Eigen::Vector3d* com_target_m = nullptr;
  double pitch_ref_rad = 0.0;                  // torso pitch command offset (impulse)
  double push_N = 0.0;                         // vertical push on the torso (+z up)
  Eigen::Vector3d com_true_m = Eigen::Vector3d::Zero();  // the plant's COM (World)
  double torso_z_m = 0.0, torso_tilt_deg = 0.0;
  double slip_m = 0.0;                         // largest horizontal slip of an anchored contact point
  double foot_tilt_deg[2] = {0.0, 0.0};        // left, right
  bool contacts_read = false;                  // foot_fz_N read this tick (see DracoCaseSim::read_contacts_every)
  double foot_fz_N[2] = {0.0, 0.0};            // Bullet's vertical contact force on each foot (after the last step)
  bool fell = false;
};

class DracoCaseSim {
 public:
  // plant: the simulated robot (payload included); nominal: the WBC's model (no payload).
  DracoCaseSim(const DracoSpec& spec, const DracoCase& dc, std::shared_ptr<const physics::RobotModel> plant,
               std::shared_ptr<const physics::RobotModel> nominal);
  DracoCaseSim(const DracoCaseSim&) = delete;
  DracoCaseSim& operator=(const DracoCaseSim&) = delete;

  bool done() const { return fell_ || i_ >= steps_; }
  // One tick. Throws SimulationError naming the case, time and joint when the state or torque diverges.
  const DracoTick& step();
  // Bullet's foot contact forces are read on ticks i % every == 0 (0: never); they cost a contact scan.
  void read_contacts_every(int every) { contacts_every_ = every; }

  // New parameters from the next tick (the session's set()): disturbance, fall limits, the controller's
  // laws and weights (a changed WbcParams restarts the controller: q_des memory, QP warm start), and the
  // payload (the payload link's mass and inertia in the running World).
  // restart_controller: the laws or weights changed.
  void update(const DracoSpec& spec, const DracoCase& dc, bool restart_controller);

  // Live inputs (draco_inputs(), checked), started at the next tick: a vertical push impulse through the
  // true COM, a sine push on or off (it replaces the file's sine push), the Fig. 7 hip-pitch (torso
  // pitch reference) impulse. They add to the file's disturbance in push_N and pitch_ref_rad.
  void start_input(const std::string& name, const std::map<std::string, double>& args);
  // The mouse spring (session.h's LinkSpring, in this case's World frame) from the next tick until
  // released; m_eff is the mass of the link's subtree (MuJoCo's choice). Applied as an external force
  // at the picked point. Throws InputError for an unknown link.
  void hold_spring(const std::optional<LinkSpring>& spring);
  const std::optional<LinkSpringState>& spring_state() const { return spring_state_; }

  std::int64_t ticks() const { return i_; }    // ticks done
  std::int64_t steps() const { return steps_; }
  double dt_s() const { return spec_.dt_s; }
  const DracoCase& case_spec() const { return case_; }
  bool fell() const { return fell_; }
  double fall_time_s() const { return fall_time_s_; }
  const std::string& fall_reason() const { return fall_reason_; }
  double torso_z0_m() const { return torso_z0_; }
  double com_z_target_m() const { return refs_.com_position_m.z(); }
  const physics::World& world() const { return *world_; }
  int body() const { return body_; }
  const physics::RobotModel& nominal() const { return *nominal_; }
  const ctrl::FloatingBaseState& state() const { return st_; }

 private:
  void compute_disturbance(double t);
  void check_torques(double t) const;
  void measure_balance();
  void check_fall(double t);
  void apply_and_step();

  DracoSpec spec_;  // the case's parameters (cases and controllers left out)
  DracoCase case_;
  std::shared_ptr<const physics::RobotModel> nominal_;
  std::unique_ptr<physics::World> world_;
  int body_ = -1, torso_link_ = -1, lfoot_ = -1, rfoot_ = -1, payload_link_ = -1;
  double payload_link_mass0_kg_ = 0.0;  // the nominal mass of the payload link
  std::unique_ptr<physics::ControlModel> cmodel_;
  std::unique_ptr<ctrl::WholeBodyController> wbc_;
  ctrl::FloatingBaseState st_;
  ctrl::WbcReferences refs_;
  Eigen::Quaterniond torso_q0_;
  int torso_frame_ = -1, lf_frame_ = -1, rf_frame_ = -1, k_contacts_ = 0;
  std::vector<Eigen::Vector2d> anchor_;
  std::vector<char> anchored_;
  double foot_fault_s_[2] = {0.0, 0.0};
  double foot_low_m_[2] = {0.0, 0.0};
  double torso_z0_ = 0.0;
  Eigen::VectorXd tau_;
  std::int64_t i_ = 0, steps_ = 0;
  int contacts_every_ = 0;
  bool fell_ = false;
  double fall_time_s_ = 0.0;
  std::string fall_reason_, where_;
  DracoTick tick_;
  struct LiveInputs {
    bool file_sine_push = true;
    std::vector<Pulse> pushes, pitch_impulses;   // [N s], [rad s]
    bool sine_on = false;
    double sine_amplitude_N = 0.0, sine_f_hz = 0.0, sine_phase_rad = 0.0;
  } live_;
  std::optional<LinkSpring> spring_;
  int spring_link_ = -1;
  double spring_mass_kg_ = 0.0;
  std::optional<Eigen::Vector3d> spring_x_prev_m_;
  std::optional<LinkSpringState> spring_state_;
};

// Every live input a DRACO session takes (Session::inputs()).
std::span<const InputSpec> draco_inputs();

// The columns of timeseries.csv (t_s, base pose, COM, torso pitch reference, push, per joint q, q_des,
// tau_act, tau_ll, tau_wbc, QP contact forces, Bullet foot forces, QP status, slip and foot tilts).
std::vector<std::string> draco_columns(const physics::RobotModel& nominal, const ctrl::FloatingBaseState& state);
// One row of those columns from a tick (foot forces as read; 0 when not read this tick).
void draco_row(const DracoTick& tick, double* row);

// Opens every case of a DRACO experiment file (shipped name or path) with options.overrides, built as
// the batch runner builds them (PD dampings tuned by impulse overshoot are searched here too).
std::unique_ptr<Session> open_draco_session(const std::string& name_or_path, const RunOptions& options);

}  // namespace phd::exp
