// SPDX-License-Identifier: BSD-3-Clause
// What the whole-body controller knows of a floating-base robot at one tick: plain data, filled by the
// rigid-body model (physics/control_model.h: MuJoCo or DART) and read by the controllers (which never see
// a physics engine).
//
// Generalised velocity, nv = 6 + n_joints:
//   qdot = [ w_base (3) ; v_base (3) ; qd_joints (n) ]
// where [w_base; v_base] is the base link's twist in the BASE frame (DART FreeJoint convention: angular
// first), and qd_joints follow the RobotModel DoF order. Dynamics:  M qddot + h = S' tau + sum_i J_i' f_i
// with S = [0_{n x 6}  I_n] and f_i the world-frame contact force at point i.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace phd::ctrl {

struct PointJacobian {
  std::string name;                    // e.g. "left_toe"
  int link = -1;                       // RobotModel link index
  Eigen::Vector3d position_world_m = Eigen::Vector3d::Zero();
  Eigen::MatrixXd J;                   // [3 x nv] world-frame linear velocity of the point
  Eigen::Vector3d Jdot_qdot = Eigen::Vector3d::Zero();  // [3] m/s^2
};

struct FrameJacobian {
  std::string name;                    // e.g. "torso"
  int link = -1;
  Eigen::Isometry3d world_from_frame = Eigen::Isometry3d::Identity();
  Eigen::MatrixXd J;                   // [6 x nv] world-frame [angular; linear] velocity of the frame origin
  Eigen::Matrix<double, 6, 1> Jdot_qdot = Eigen::Matrix<double, 6, 1>::Zero();
};

struct FloatingBaseState {
  double time_s = 0.0;
  Eigen::Isometry3d world_from_base = Eigen::Isometry3d::Identity();
  Eigen::VectorXd q_joints;            // [n] rad
  Eigen::VectorXd qdot;                // [nv]
  Eigen::MatrixXd M;                   // [nv x nv] kg, kg m, kg m^2
  Eigen::VectorXd h;                   // [nv] Coriolis, centrifugal and gravity terms
  Eigen::Vector3d com_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::MatrixXd J_com;               // [3 x nv]
  Eigen::Vector3d Jdot_qdot_com = Eigen::Vector3d::Zero();
  std::vector<FrameJacobian> frames;   // task frames (torso, feet, ...)
  std::vector<PointJacobian> contacts; // candidate contact points (toe and heel of each foot)

  int nv() const { return static_cast<int>(qdot.size()); }
  int n_joints() const { return static_cast<int>(q_joints.size()); }
};

}  // namespace phd::ctrl
