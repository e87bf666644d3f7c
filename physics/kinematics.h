// SPDX-License-Identifier: BSD-3-Clause
// Forward kinematics over the RobotModel alone (no physics engine): link frames from joint positions.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "physics/robot_model.h"

namespace phd::physics {

// Transform of a moving joint at position q (rad or m): joint frame at q=0 -> child link frame.
Eigen::Isometry3d joint_motion(const Joint& joint, double q);

// world_from_link for every link, in model order. q: [model.num_dofs].
// out is resized once; call with the same vector to avoid allocation in a loop.
void forward_kinematics(const RobotModel& model, const Eigen::Isometry3d& world_from_root,
                        const Eigen::VectorXd& q, std::vector<Eigen::Isometry3d>& out);

}  // namespace phd::physics
