// SPDX-License-Identifier: BSD-3-Clause
// The whole-body-control model (control_model.h) computed with DART from the same URDF file the Bullet
// World simulates: DART's DartLoader reads model.source_path as a floating-base skeleton (root FreeJoint).
// The base velocity convention of the contract is DART's FreeJoint convention; joints follow the
// RobotModel DoF order (DART's own DoF order is mapped to it in one place, dart_model.cc: DofMap). DART is
// a private dependency: this header does not include it.
//
// M is summed from DART's per-link compact Jacobians (composite-inertia identity, dart_model.cc);
// forward_dynamics() is DART's articulated-body algorithm, an independent check of it.
#pragma once

#include <memory>

#include "physics/control_model.h"

namespace phd::physics {

class DartRobotModel final : public ControlModel {
 public:
  // Throws InputError when DART cannot read the file or its joints do not match the RobotModel.
  DartRobotModel(std::shared_ptr<const RobotModel> model, const ControlModelOptions& options);
  ~DartRobotModel() override;

  ControlModelLibrary library() const override { return ControlModelLibrary::Dart; }
  void set_state(const Eigen::Isometry3d& world_from_base, const Eigen::VectorXd& q_joints,
                 const Eigen::VectorXd& qdot) override;
  void update(ctrl::FloatingBaseState& out) const override;
  // DART's articulated-body algorithm (or M, h with the Diagonal armature, which DART cannot carry).
  Eigen::VectorXd forward_dynamics(const Eigen::VectorXd& tau_Nm) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace phd::physics
