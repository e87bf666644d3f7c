// SPDX-License-Identifier: BSD-3-Clause
// A robot from a RobotModel simulated in MuJoCo (for comparison with the Bullet World). The MJCF is
// generated from the RobotModel (mjcf_from_model): bodies nested along the tree, a free joint at the
// root, hinge/slide joints with MuJoCo's (diagonal) armature, <inertial> with the full inertia tensor,
// sphere/box/cylinder colliders that touch only the ground plane z = 0 (no self contact), Euler
// integrator. Inputs are joint torques. Joint limits are not enforced.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "physics/robot_model.h"

namespace phd::physics {

struct MujocoWorldOptions {
  double dt_s = 1e-3;
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};
  double ground_friction = 0.8;
  std::vector<double> armature_kgm2;    // [num_dofs] kg m^2, empty: none
  void validate(const RobotModel& model) const;  // throws std::invalid_argument naming the field
};

// The MJCF text MujocoWorld compiles (floating base).
std::string mjcf_from_model(const RobotModel& model, const MujocoWorldOptions& options);

class MujocoWorld {
 public:
  MujocoWorld(std::shared_ptr<const RobotModel> model, const MujocoWorldOptions& options);
  ~MujocoWorld();
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;

  void set_state(const Eigen::Isometry3d& world_from_root, const Eigen::VectorXd& q_rad);  // zero velocity
  void set_joint_torques(const Eigen::VectorXd& tau_Nm);  // held until changed
  void step();
  double time_s() const;
  void joint_positions(Eigen::VectorXd& q_rad) const;
  void joint_velocities(Eigen::VectorXd& qd_rad_s) const;
  Eigen::Isometry3d root_pose() const;
  int num_contacts() const;

 private:
  struct Impl;
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace phd::physics
