// The DRACO experiments of the paper's Section IV (eq. 15-26, Figs. 7-9): the floating-base biped on its
// line feet, balanced by the whole-body controller (controllers/whole_body_controller.h) with PD or PHD
// at the acceleration level (eq. 21 / 23) and PD, PHD or the mass-dependent damping (eq. 3-6) at the low
// level (eq. 25), chosen per controller. Cases are controllers x torso payloads.
//
// Per tick (1 kHz):
//   Bullet World (floating base, ground plane, armature) -> ControlModel::set_state_from_world + update
//   (robot.control_model: "mujoco", default, or "dart"; the two agree to round-off, control_model.h)
//   -> FloatingBaseState -> WholeBodyController::update(state, refs) -> World::set_joint_torques -> step.
//   References: COM at its initial position, torso orientation at its initial one (level), joint
//   posture draco::nominal_joint_positions (lowest priority).
// Disturbances ([disturbance] type):
//   none                 draco_stand: balance only.
//   sine_push            F_z(t) = A sin(2 pi f (t - t0)) on the torso at (x_com, y_com, z_torso): along the
//                        vertical through the (true) centre of mass (Figs. 8-9). Loop energy per push period
//                        of tau_LL over dq = q_des - q (eq. 14 style, spring part closed) per joint.
//   torso_pitch_impulse  R_des = R_y(theta(t)) R_0 with theta a rectangular pulse of area I [rad s] over
//                        width w: an impulse in the torso (hip) pitch command given to KinWBC, roll, yaw and
//                        COM held (Fig. 7). impulse_metrics on the hip pitch and knee angles.
// Payload: extra mass on the payload link (torso) of the SIMULATED robot only (UrdfLoadOptions
// link_mass_kg: the link's inertia tensor scales with its mass, same centre of mass). The WBC's model
// (ControlModel, built from the nominal URDF) always stays nominal: the controller is not told
// about the payload, which is the paper's point (PHD needs no model of the inertia change).
// PD "match_to": the PD levels of a controller take the damping ratio of a PHD controller, zeta = beta/pi
// (inertia independent, impedance.h): acceleration level kd_j = 2 zeta_j sqrt(kp_j) (unit inertia: the QP
// multiplies by M), low level b_j = 2 zeta_j sqrt(k_j M_jj(q0)) with M_jj the nominal joint inertia
// (diagonal of the model's mass matrix at the nominal stance, armature included). Same stiffness as the
// PHD. With match_by = "impulse_overshoot" both PD dampings are then scaled by one factor s, bisected (9
// runs, log scale in [0.02, 5]) so that the PD's hip-pitch impulse overshoot at the first payload equals
// the PHD's: M_jj overestimates the inertia of the coupled torso-pitch mode, so the M_jj match alone gives
// a PD far more damped than the PHD there (overshoot 0.005 vs 0.49); s ~ 0.25 makes them equivalent
// (Fig. 7 a-b), and the payload cases then show what each law does with an inertia it was not tuned for.
// Impulse metrics: impulse_metrics on q - q_ref, q_ref the same case run without the impulse
// (disturbance.reference_run, default on): the unknown payload makes the robot sag, and PD ring, for
// seconds, which is not the impulse response. Without it: a baseline continuing the pre-impulse drift.
// Balance metrics per case: max |z_torso - z_torso(0)|, max COM error, max horizontal displacement of a
// toe/heel point while it stays below contact_height_m (re-anchored at each touchdown), max foot and
// torso tilt from the vertical, QP failures; fall: torso drop, torso tilt, or a foot tilted/lifted for
// longer than fall.foot_time_s -> the case stops and reports fell = true.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controllers/whole_body_controller.h"
#include "experiments/config.h"
#include "experiments/experiment.h"
#include "physics/control_model.h"

namespace phd::exp {

// Gains per leg joint (hip_yaw, hip_roll, hip_pitch, knee, ankle), the same for both legs.
using LegValues = std::vector<double>;  // [5]

struct DracoController {
  std::string name;
  std::string acceleration = "pd";       // "pd" (eq. 21) or "phd" (eq. 23)
  LegValues acc_k_per_s2, acc_b_per_s;   // PD: kp, kd; PHD: k (acc_b unused)
  LegValues acc_beta, acc_n_radps2, acc_d_radps;  // PHD
  std::string low_level = "pd";          // "pd", "phd" or "mass_dependent" (eq. 25)
  LegValues ll_k_Nm_per_rad, ll_b_Nms_per_rad;
  LegValues ll_beta, ll_n_Nm, ll_d_radps;
  double ll_zeta = 0.2;                  // mass_dependent: damping ratio of eq. 6
  std::string match_to;                  // PD dampings synced to this PHD controller (empty: as given)
  // "inertia": zeta = beta/pi at M_jj(q0) (see top); "impulse_overshoot": those dampings times one common
  // scale s, found by bisection so that this PD's hip-pitch impulse overshoot at the first payload equals
  // the match_to controller's (the "equivalent overshoot" of Fig. 7 a-b), torso_pitch_impulse only.
  std::string match_by = "inertia";
  double damping_scale = 1.0;            // s (1 for "inertia")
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
  double knee_rad = 1.6;
  std::vector<double> payloads_kg{0.0};
  physics::ControlModelLibrary control_model = physics::ControlModelLibrary::Mujoco;  // the WBC's model
  // [wbc]
  ctrl::WbcParams wbc_base;  // weights, limits, task gains; laws filled per controller
  // [disturbance]
  std::string disturbance = "none";  // none, sine_push, torso_pitch_impulse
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
  int decimate = 10;

  std::vector<DracoController> controllers;
  std::vector<DracoCase> cases;
};

// Reads every draco key of the experiment file (fails on bad values; call check_unknown_keys after).
DracoSpec read_draco_spec(Config& config);

// Runs the cases and fills ctx.summary["cases"]. Throws InputError / SimulationError.
void run_draco_experiment(RunContext& ctx);

}  // namespace phd::exp
