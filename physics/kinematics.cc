// SPDX-License-Identifier: BSD-3-Clause
#include "physics/kinematics.h"

#include <stdexcept>

namespace phd::physics {

Eigen::Isometry3d joint_motion(const Joint& joint, double q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  switch (joint.type) {
    case JointType::Revolute:
    case JointType::Continuous: t.linear() = Eigen::AngleAxisd(q, joint.axis).toRotationMatrix(); break;
    case JointType::Prismatic: t.translation() = q * joint.axis; break;
    case JointType::Fixed: break;
  }
  return t;
}

void forward_kinematics(const RobotModel& model, const Eigen::Isometry3d& world_from_root, const Eigen::VectorXd& q,
                        std::vector<Eigen::Isometry3d>& out) {
  if (q.size() != model.num_dofs) throw std::invalid_argument("forward_kinematics: q has the wrong size");
  out.resize(model.links.size());
  out[0] = world_from_root;
  for (size_t j = 0; j < model.joints.size(); ++j) {
    const Joint& joint = model.joints[j];
    const double qj = joint.moves() ? q[joint.dof_index] : 0.0;
    out[j + 1] = out[joint.parent_link] * joint.parent_from_joint * joint_motion(joint, qj);
  }
}

}  // namespace phd::physics
