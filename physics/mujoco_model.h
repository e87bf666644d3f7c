// SPDX-License-Identifier: BSD-3-Clause
// The whole-body-control model (control_model.h) computed with MuJoCo 2.2 from an MJCF generated from the
// RobotModel (physics/mjcf.h: no colliders, a site per task frame and contact point).
//
// One update runs MuJoCo's smooth dynamics stages only (no collision, no constraint solver):
//   mj_kinematics, mj_comPos, mj_crb (M), mj_comVel, mj_rne (h), mj_rnePostConstraint (accelerations)
// then reads M (mj_fullM), site Jacobians and site accelerations; the centre of mass's Jacobian and bias
// acceleration follow from M's and h's base rows (mujoco_model.cc). forward_dynamics() takes MuJoCo's own
// route instead (its sparse factor of M, mj_solveM), a check on update().
//
// MuJoCo's free-joint velocity is [v_origin_world (3); w_base (3)]; the contract's is [w_base; v_base]
// with v_base = R' v_origin_world. So qvel_mj = T(q) qdot with T's base block [[0, R], [I, 0]], and
//   M = T' M_mj T,   h = T' (h_mj + M_mj Tdot qdot),   J = J_mj T,   Jdot qdot = J_mj Tdot qdot + (Jdot qdot)_mj
// where Tdot qdot = [R (w_base x v_base); 0]: the contract's qddot = 0 is MuJoCo's qacc = Tdot qdot,
// which is what mj_rne and mj_rnePostConstraint are given.
//
// Armature: Diagonal is MuJoCo's joint armature. ChildLinkInertia adds a_j axis axis' to the child
// body's inertia after compilation (MuJoCo's compiler rejects such a tensor, which breaks the triangle
// inequality of a rigid body's principal moments, but its dynamics take it as it is).
#pragma once

#include <memory>

#include "physics/control_model.h"

namespace phd::physics {

class MujocoRobotModel final : public ControlModel {
 public:
  // Throws InputError when MuJoCo cannot compile the generated MJCF.
  MujocoRobotModel(std::shared_ptr<const RobotModel> model, const ControlModelOptions& options);
  ~MujocoRobotModel() override;

  ControlModelLibrary library() const override { return ControlModelLibrary::Mujoco; }
  void set_state(const Eigen::Isometry3d& world_from_base, const Eigen::VectorXd& q_joints,
                 const Eigen::VectorXd& qdot) override;
  void update(ctrl::FloatingBaseState& out) const override;
  // qddot [nv] from MuJoCo's factor of M and its bias forces (not from update()'s M and h).
  Eigen::VectorXd forward_dynamics(const Eigen::VectorXd& tau_Nm) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace phd::physics
