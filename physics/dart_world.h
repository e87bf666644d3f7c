// SPDX-License-Identifier: BSD-3-Clause
// A robot from a RobotModel simulated in DART's own world (for comparison with the Bullet World): the
// URDF loaded by DartLoader with a floating base, a static ground box (top face z = 0), DART's collision
// detector and its LCP contact solver. Inputs are joint torques (e.g. joint PD computed by the caller).
// Armature is modelled as physics::World does in Bullet (child-link inertia, see dart_model.h); joint
// limits are not enforced (DART 6.12 loader default).
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "physics/robot_model.h"

namespace phd::physics {

struct DartWorldOptions {
  double dt_s = 1e-3;
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};
  double ground_friction = 0.8;            // Coulomb coefficient of the ground and the robot's colliders
  std::vector<double> armature_kgm2;       // [num_dofs] kg m^2, empty: none
  void validate(const RobotModel& model) const;  // throws std::invalid_argument naming the field
};

class DartWorld {
 public:
  DartWorld(std::shared_ptr<const RobotModel> model, const DartWorldOptions& options);
  ~DartWorld();
  DartWorld(const DartWorld&) = delete;
  DartWorld& operator=(const DartWorld&) = delete;

  // Root pose and joint positions [num_dofs], all velocities zero.
  void set_state(const Eigen::Isometry3d& world_from_root, const Eigen::VectorXd& q_rad);
  void set_joint_torques(const Eigen::VectorXd& tau_Nm);   // held until changed
  void step();
  double time_s() const;
  void joint_positions(Eigen::VectorXd& q_rad) const;
  void joint_velocities(Eigen::VectorXd& qd_rad_s) const;
  Eigen::Isometry3d root_pose() const;
  int num_contacts() const;                                  // after the last step

 private:
  struct Impl;
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace phd::physics
