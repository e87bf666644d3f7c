// SPDX-License-Identifier: BSD-3-Clause
// Closed-form dynamics of a fixed-base robot with one moving joint (the rod rig), and the reference
// integrator used to check Bullet.
//
// Everything downstream of the joint is one rigid body (fixed joints only), so, with q the joint angle,
//   J qdd = tau_g(q) + tau                         (eq. 11/12 of the paper, tau = all applied torques)
//   J      = sum over links of (I_com + m (|r|^2 I - r r')) projected on the axis   [kg m^2]
//   tau_g  = axis . (c(q) x m g)                   c(q): composite COM relative to the joint, world frame
//
// <mimic> joints that follow the moving joint (q_m = multiplier q + offset; a gripper's second finger)
// stay moving joints of the locked model, each its own DoF driven by the master. The motion is then one
// coordinate q with the generalized velocity qdot_all = s qd, s = [1, multiplier...] (each multiplier in
// rad/rad or m/rad), so the inertia the joint feels is
//   J_eff(q) = s' M(q) s = sum over links of (m |v_com|^2 + w' I w)               [kg m^2]
// with v_com, w the link's COM velocity and angular velocity at qd = 1 rad/s, and tau_g(q) = s' G(q) =
// sum of m g . v_com. Both come from the kinematics (not the cos/sin form of one rigid body).
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "physics/robot_model.h"

namespace phd::physics {

// The moving part of a locked model with <mimic> followers: its kinematics, masses (scaled) and gravity.
struct FollowerKinematics {
  RobotModel model;                                   // the locked model (the joint and its followers move)
  Eigen::Isometry3d world_from_root = Eigen::Isometry3d::Identity();
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};
  std::vector<double> mass_kg;                        // [links], mass_scale applied
  std::vector<double> inertia_scale;                  // [links], mass_scale (the tensor scales with the mass)
  std::vector<Eigen::Vector3d> com_at_zero_m;         // [links] link COMs at q = 0, world frame [m]
  double gravity_torque_Nm(double q_rad) const;       // s' G(q)
  double effective_inertia_kgm2(double q_rad) const;  // s' M(q) s
  double potential_energy_J(double q_rad) const;      // -sum m g . c(q), relative to q = 0
};

struct SingleDofDynamics {
  double inertia_kgm2 = 0.0;                        // J about the joint axis
  double mass_kg = 0.0;                             // moving mass
  Eigen::Vector3d com_joint_m = Eigen::Vector3d::Zero();  // composite COM in the joint frame at q = 0
  Eigen::Vector3d axis_joint = Eigen::Vector3d::UnitY();   // unit axis, joint frame
  Eigen::Matrix3d world_from_joint0 = Eigen::Matrix3d::Identity();  // rotation of the joint frame at q = 0
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};

  // With Rodrigues' formula the composite COM moves as c(q) = u cos q + v sin q + w (world frame), so
  //   tau_g(q) = A cos q + B sin q,  A = m axis.(u x g),  B = m axis.(v x g)       [N m]
  //   V(q)     = -m g.c(q)                                                           [J]
  double gravity_cos_Nm = 0.0, gravity_sin_Nm = 0.0;  // A, B
  double height_cos_J = 0.0, height_sin_J = 0.0;      // -m g.u, -m g.v
  // Set when <mimic> joints follow the joint: gravity and energy from the kinematics, inertia_kgm2 is
  // J_eff at the q it was evaluated at, A and B are unused (0).
  std::shared_ptr<const FollowerKinematics> followers;

  // Gravity torque about the joint at angle q [N m].
  double gravity_torque_Nm(double q_rad) const {
    if (followers) return followers->gravity_torque_Nm(q_rad);
    return gravity_cos_Nm * std::cos(q_rad) + gravity_sin_Nm * std::sin(q_rad);
  }
  // Gravitational potential energy relative to q = 0 [J].
  double potential_energy_J(double q_rad) const {
    if (followers) return followers->potential_energy_J(q_rad);
    return height_cos_J * (std::cos(q_rad) - 1.0) + height_sin_J * std::sin(q_rad);
  }
};

// The model with only joint `moving` (and the <mimic> joints that follow it) left moving: every other
// moving joint j becomes a fixed joint at position locked[j] (rad or m; its frame moved by that motion, so
// forward kinematics at q = 0 puts the links where the full model puts them at the locked positions).
// locked has one entry per joint (those of fixed joints, of `moving` and of its followers are ignored).
// The DoF numbering then has the DoF of `moving` and one per follower, in joint order.
RobotModel lock_all_joints_but(const RobotModel& model, int moving, const std::vector<double>& locked);

// The DoF of the joint no <mimic> drives (the rod's joint) in a model whose other DoFs follow it.
int rod_dof(const RobotModel& model);
// Every DoF's position [num_dofs] with the rod's joint at q (rad): followers at multiplier q + offset.
void rod_dof_positions(const RobotModel& model, double q_rad, Eigen::VectorXd& out);
// Every DoF's velocity [num_dofs] with the rod's joint at qd (rad/s): followers at multiplier qd.
void rod_dof_velocities(const RobotModel& model, double qd_rad_s, Eigen::VectorXd& out);

// Throws InputError unless the model has exactly one moving joint that no <mimic> drives, revolute or
// continuous, every other moving joint a <mimic> of it, and everything else fixed. mass_scale multiplies
// the mass of the named links (e.g. a tip-mass estimation error for a predicted gravity compensation).
// With followers, inertia_kgm2 is J_eff = s' M s at q = q_ref_rad (one rigid body's J is the same at
// every q, so q_ref_rad does not change it).
SingleDofDynamics single_dof_dynamics(const RobotModel& model, const Eigen::Isometry3d& world_from_root,
                                      const Eigen::Vector3d& gravity_mps2,
                                      const std::map<std::string, double>& mass_scale = {}, double q_ref_rad = 0.0);

// Classic RK4 over J qdd = tau_g(q) + tau(t, q, qd). torque_Nm is held constant over a step when
// hold_torque is true (zero-order hold, as a 1 kHz controller driving Bullet does).
class Rk4SingleDof {
 public:
  // Throws std::invalid_argument for dynamics with followers (J_eff varies with q: not this closed form).
  explicit Rk4SingleDof(const SingleDofDynamics& dyn);
  // One step of dt with a constant applied torque.
  void step(double dt_s, double torque_Nm);
  double q_rad = 0.0;
  double qd_rad_s = 0.0;
  double energy_J() const;  // kinetic + gravitational potential (zero at q = 0)

 private:
  double accel(double q, double tau) const { return (dyn_.gravity_torque_Nm(q) + tau) / dyn_.inertia_kgm2; }
  SingleDofDynamics dyn_;
};

}  // namespace phd::physics
