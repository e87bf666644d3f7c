// SPDX-License-Identifier: BSD-3-Clause
// Shared by the DRACO benchmarks: the plain joint PD that holds the nominal stance, and Bullet's bare
// step of the robot under it (the machine-speed reference the DRACO issue quotes: about 29 us).
#pragma once

#include <Eigen/Dense>
#include <chrono>
#include <memory>
#include <string>

#include "physics/draco_robot.h"
#include "physics/world.h"

namespace phd::bench {

inline std::string draco_urdf() { return std::string(PHDLAB_SOURCE_DATA_DIR) + "/" + physics::draco::kUrdfPath; }
constexpr int kDracoResetEvery = 500;  // steps between re-placements in the nominal stance

// tau = kp (q0 - q) - kd qd: kp 1000 N m/rad, kd 50 N m s/rad (ankles: 300, 5).
struct DracoJointPd {
  Eigen::VectorXd q0, kp, kd, q, qd, tau;
  explicit DracoJointPd(const physics::RobotModel& m) {
    namespace dr = physics::draco;
    q0 = dr::nominal_joint_positions(m);
    const auto arm = dr::armature_kgm2(m);
    kp.resize(m.num_dofs);
    kd.resize(m.num_dofs);
    for (int d = 0; d < m.num_dofs; ++d) {
      const bool ankle = arm[d] < dr::kHipArmature_kgm2;
      kp[d] = ankle ? 300.0 : 1000.0;
      kd[d] = ankle ? 5.0 : 50.0;
    }
    tau.resize(m.num_dofs);
  }
  const Eigen::VectorXd& torques() {
    tau = kp.cwiseProduct(q0 - q) - kd.cwiseProduct(qd);
    return tau;
  }
};

// The bare robot under DracoJointPd in physics::World (10 solver iterations, ground friction 0.7, 1 ms),
// re-placed in the stance every kDracoResetEvery steps.
class DracoBareBullet {
 public:
  DracoBareBullet()
      : model_(physics::draco::load(draco_urdf(), false)),
        pd_(*model_),
        root_(physics::draco::standing_root_pose(*model_, pd_.q0)),
        world_({.dt_s = 1e-3, .solver_iterations = 10, .ground_plane = true, .ground_friction = 0.7}),
        body_(world_.add_body(model_, physics::draco::body_options(*model_, root_))) {}
  void step() {
    if (k_++ % kDracoResetEvery == 0) {
      world_.set_root_state(body_, root_, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      world_.set_joint_state(body_, pd_.q0, Eigen::VectorXd::Zero(model_->num_dofs));
    }
    world_.joint_positions(body_, pd_.q);
    world_.joint_velocities(body_, pd_.qd);
    world_.set_joint_torques(body_, pd_.torques());
    world_.step();
  }
  int contacts() const { return static_cast<int>(world_.contacts(body_).size()); }
  const physics::World& world() const { return world_; }
  int body() const { return body_; }
  const std::shared_ptr<const physics::RobotModel>& model() const { return model_; }
  // Mean wall time of one step over `steps` steps (us).
  double time_us(int steps) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; ++i) step();
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / steps;
  }

 private:
  std::shared_ptr<const physics::RobotModel> model_;
  DracoJointPd pd_;
  Eigen::Isometry3d root_;
  physics::World world_;
  int body_;
  long k_ = 0;
};

}  // namespace phd::bench
