// SPDX-License-Identifier: BSD-3-Clause
// MJCF generated from a RobotModel, and its compilation by MuJoCo: shared by MujocoWorld (a peer
// simulator) and MujocoRobotModel (the whole-body-control model). Internal to phd_physics.
//
// Bodies nest along the tree in RobotModel link order; each body frame is its URDF link frame (a URDF
// joint frame is its child link's frame), a free joint at the root, hinge/slide joints at the body
// origins, <inertial> with the full tensor about the COM.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "physics/robot_model.h"

namespace phd::physics {

struct MjcfSite {
  std::string name;
  int link = -1;                                          // RobotModel link index
  Eigen::Isometry3d link_from_site = Eigen::Isometry3d::Identity();
};

struct MjcfSpec {
  double dt_s = 1e-3;
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};
  std::vector<double> joint_armature_kgm2;  // [num_dofs] MuJoCo's (diagonal) joint armature, empty: none
  bool joint_damping = true;                // URDF <dynamics damping> as MuJoCo joint damping (N m s/rad);
                                            // off for the control model, whose h has none
  bool colliders = true;                    // sphere/box/cylinder geoms touching only the ground plane z = 0
  double ground_friction = 0.8;             // with colliders
  std::vector<MjcfSite> sites;
};

std::string write_mjcf(const RobotModel& model, const MjcfSpec& spec);

// The MJCF names of a link's body and of a joint: the URDF's, except names MuJoCo or this writer reserve
// (the body "world", the free joint "root"), which get a suffix that no other link or joint has. Look
// bodies and joints of the compiled model up by these.
std::string mjcf_body_name(const RobotModel& model, int link);
std::string mjcf_joint_name(const RobotModel& model, int joint);

// Compiles MJCF text held in memory. Throws InputError naming source_path and MuJoCo's message.
mjModel* compile_mjcf(const std::string& xml, const std::string& source_path);

}  // namespace phd::physics
