// SPDX-License-Identifier: BSD-3-Clause
// Closed-form dynamics of a fixed-base robot with one moving joint (the rod rig), and the reference
// integrator used to check Bullet.
//
// Everything downstream of the joint is one rigid body (fixed joints only), so, with q the joint angle,
//   J qdd = tau_g(q) + tau                         (eq. 11/12 of the paper, tau = all applied torques)
//   J      = sum over links of (I_com + m (|r|^2 I - r r')) projected on the axis   [kg m^2]
//   tau_g  = axis . (c(q) x m g)                   c(q): composite COM relative to the joint, world frame
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "physics/robot_model.h"

namespace phd::physics {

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

  // Gravity torque about the joint at angle q [N m].
  double gravity_torque_Nm(double q_rad) const {
    return gravity_cos_Nm * std::cos(q_rad) + gravity_sin_Nm * std::sin(q_rad);
  }
  // Gravitational potential energy relative to q = 0 [J].
  double potential_energy_J(double q_rad) const {
    return height_cos_J * (std::cos(q_rad) - 1.0) + height_sin_J * std::sin(q_rad);
  }
};

// The model with only joint `moving` left moving: every other moving joint j becomes a fixed joint at
// position locked[j] (rad or m; its frame moved by that motion, so forward kinematics at q = 0 puts the
// links where the full model puts them at the locked positions). locked has one entry per joint (those
// of fixed joints and of `moving` are ignored). The DoF numbering then has the one DoF of `moving`.
RobotModel lock_all_joints_but(const RobotModel& model, int moving, const std::vector<double>& locked);

// Throws InputError unless the model has exactly one moving joint that is revolute or continuous and
// everything after it is fixed. mass_scale multiplies the mass of the named links (e.g. a tip-mass
// estimation error for a predicted gravity compensation); inertia is not needed for that use.
SingleDofDynamics single_dof_dynamics(const RobotModel& model, const Eigen::Isometry3d& world_from_root,
                                      const Eigen::Vector3d& gravity_mps2,
                                      const std::map<std::string, double>& mass_scale = {});

// Classic RK4 over J qdd = tau_g(q) + tau(t, q, qd). torque_Nm is held constant over a step when
// hold_torque is true (zero-order hold, as a 1 kHz controller driving Bullet does).
class Rk4SingleDof {
 public:
  explicit Rk4SingleDof(const SingleDofDynamics& dyn) : dyn_(dyn) {}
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
