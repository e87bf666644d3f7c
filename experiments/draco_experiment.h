// SPDX-License-Identifier: BSD-3-Clause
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
//
// Files: draco_keys (the key table), draco_spec (reading, physics derivation), draco_session (a case as
// a steppable object, and the Session of every case), draco_summary (recorder, metrics, CSV, JSON,
// the overshoot match), this runner.
#pragma once

#include "experiments/draco_spec.h"
#include "experiments/experiment.h"

namespace phd::exp {

// Runs the cases and fills ctx.summary["cases"]. Throws InputError / SimulationError.
void run_draco_experiment(RunContext& ctx);

}  // namespace phd::exp
