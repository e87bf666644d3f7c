// SPDX-License-Identifier: BSD-3-Clause
// A DRACO experiment file read (through draco_keys()) and its physics derived: controllers, the PD
// dampings matched to a PHD controller (zeta = beta/pi at the nominal joint inertias M_jj(q0)), and the
// cases (controllers x payloads) with complete whole-body controller parameters. See draco_experiment.h
// for what the experiments do.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "controllers/whole_body_controller.h"
#include "experiments/config.h"
#include "experiments/row_stream.h"
#include "physics/control_model.h"
#include "physics/draco_robot.h"
#include "physics/robot_model.h"

namespace phd::exp {

// Gains per leg joint (hip_yaw, hip_roll, hip_pitch, knee, ankle), the same for both legs.
using LegValues = std::vector<double>;  // [5]
extern const std::vector<std::string> kDracoLegJoints;  // {"hip_yaw", ..., "ankle"}

enum class AccelerationLaw { kPd, kPhd };                       // eq. 21, eq. 23
enum class LowLevelLaw { kPd, kPhd, kMassDependent };           // eq. 25 with PD, PHD, eq. 3-6
enum class MatchBy { kInertia, kImpulseOvershoot };
enum class DracoDisturbance { kNone, kSinePush, kTorsoPitchImpulse };
// The file's words ("pd", "mass_dependent", "impulse_overshoot", "sine_push", ...).
const char* to_string(AccelerationLaw v);
const char* to_string(LowLevelLaw v);
const char* to_string(MatchBy v);
const char* to_string(DracoDisturbance v);

struct DracoController {
  std::string name;
  AccelerationLaw acceleration = AccelerationLaw::kPd;
  LegValues acc_k_per_s2, acc_b_per_s;   // PD: kp, kd; PHD: k (acc_b unused)
  LegValues acc_beta, acc_n_radps2, acc_d_radps;  // PHD
  LowLevelLaw low_level = LowLevelLaw::kPd;
  LegValues ll_k_Nm_per_rad, ll_b_Nms_per_rad;
  LegValues ll_beta, ll_n_Nm, ll_d_radps;
  double ll_zeta = 0.2;                  // mass_dependent: damping ratio of eq. 6
  std::string match_to;                  // PD dampings synced to this PHD controller (empty: as given)
  // kInertia: zeta = beta/pi at M_jj(q0); kImpulseOvershoot: those dampings times one common scale s,
  // found by bisection so that this PD's hip-pitch impulse overshoot at the first payload equals the
  // match_to controller's (the "equivalent overshoot" of Fig. 7 a-b), torso_pitch_impulse only.
  MatchBy match_by = MatchBy::kInertia;
  double damping_scale = 1.0;            // s (1 for kInertia)
};

struct DracoCase {
  std::string name;        // e.g. "pd_pd_p0.00kg"
  std::string controller;  // name of the controller table
  double payload_kg = 0.0; // extra mass on the payload link (plant only)
  ctrl::WbcParams wbc;     // complete parameters (gains per DoF)
};

struct DracoSpec {
  // [sim]
  double dt_s = 1e-3;
  double duration_s = 30.0;
  double gravity_mps2 = 9.81;
  double ground_friction = 0.7;
  int solver_iterations = 10;
  // [robot]
  std::string urdf_path;
  std::string payload_link = "torso";
  double knee_rad = 1.6;                    // robot.knee_rad, or the one solved for robot.torso_height_m
  std::optional<double> torso_height_m;     // robot.torso_height_m when given
  bool repair_inertia = false;              // robot.repair_inertia
  std::vector<std::string> package_path;    // robot.package_path (absolute), searched for package://
  std::vector<std::string> data_roots;      // the experiment's folder and the data root, for relative meshes
  physics::draco::LayoutSpec layout_spec;                              // [robot.joints], feet, armature
  physics::draco::Layout layout = physics::draco::shipped_layout();    // checked against the URDF, feet resolved
  std::vector<double> payloads_kg{0.0};
  physics::ControlModelLibrary control_model = physics::ControlModelLibrary::Mujoco;  // the WBC's model
  // [wbc]
  ctrl::WbcParams wbc_base;  // weights, limits, task gains; laws filled per controller
  // [disturbance]
  DracoDisturbance disturbance = DracoDisturbance::kNone;
  double push_amplitude_N = 0.0, push_frequency_hz = 1.0, push_start_s = 1.0;
  int push_skip_cycles = 2;           // cycles left out of the loop energy (transient)
  double impulse_rad_s = 0.0, impulse_time_s = 1.0, impulse_width_s = 0.05;
  double impulse_detrend_s = 0.5;     // the baseline's drift is fitted over this window before the impulse
  bool impulse_reference = true;      // response = run - the same run without the impulse (overrides detrend)
  // [fall]
  double fall_height_drop_m = 0.15;   // torso origin below its initial height by this much
  double fall_tilt_deg = 30.0;        // torso tilt from the vertical
  double fall_foot_tilt_deg = 15.0;   // a foot tilted beyond this ...
  double fall_foot_lift_m = 0.03;     // ... or its lowest contact point above the ground by this ...
  double fall_foot_time_s = 0.2;      // ... for longer than this
  // [balance] (criteria reported as pass/fail in the summary; the run never stops for them)
  double balance_height_m = 0.03, balance_slip_m = 0.01, balance_tilt_deg = 2.0;
  double contact_height_m = 0.005;    // a toe/heel point counts as in contact below this height
  // [output]
  bool write_timeseries = true;
  TimeseriesFormat timeseries_format = TimeseriesFormat::kCsv;
  int decimate = 10;

  std::vector<DracoController> controllers;
  std::vector<DracoCase> cases;

  std::int64_t steps() const { return std::llround(duration_s / dt_s); }
  bool matched_by_overshoot() const;  // a controller with match_by = "impulse_overshoot"
  const DracoController& controller_of(const DracoCase& dc) const;
  DracoController& controller_of(const DracoCase& dc);
};

// The URDF load options of the spec's robot (repair, package path, data roots; no meshes), for every
// load of its URDF: the nominal model, the plants with their payloads, the drawn model.
physics::UrdfLoadOptions draco_urdf_options(const DracoSpec& spec);

// Reads every draco key of the experiment file but [analysis] and [render] (fails on bad values; call
// check_unknown_keys after).
DracoSpec read_draco_spec(Config& config);

// Analysis joints, read after the spec (they need the model).
struct AnalysisJoints {
  std::vector<std::string> loop_names;
  std::vector<int> loop_dofs;
  std::string hip_name, knee_name;
  int hip_dof = -1, knee_dof = -1;
};
// Defaults: the layout's joints (both ankles, knees, hip pitches, hip rolls; the left hip pitch and knee).
AnalysisJoints read_analysis(Config& config, const physics::RobotModel& model,
                             const physics::draco::Layout& layout = physics::draco::shipped_layout());

// Index 0..4 of each DoF within its leg (hip_yaw ... ankle), from the layout's joint roles.
std::vector<int> leg_slot_of_dof(const physics::RobotModel& model,
                                 const physics::draco::Layout& layout = physics::draco::shipped_layout());

// The simulated robots: one model per payload, the payload link's mass increased by it (its inertia
// tensor scales with the mass, same centre of mass); payload 0 is the nominal model itself.
using DracoPlants = std::map<double, std::shared_ptr<const physics::RobotModel>>;
DracoPlants load_plants(const DracoSpec& spec, const std::shared_ptr<const physics::RobotModel>& nominal);

// The case with its PD dampings (acceleration kd and low-level b) multiplied by s.
DracoCase with_damping_scale(const DracoCase& dc, double s);

}  // namespace phd::exp
