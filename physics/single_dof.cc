// SPDX-License-Identifier: BSD-3-Clause
#include "physics/single_dof.h"

#include <cmath>
#include <stdexcept>

#include "physics/errors.h"
#include "physics/kinematics.h"

namespace phd::physics {

RobotModel lock_all_joints_but(const RobotModel& model, int moving, const std::vector<double>& locked) {
  if (moving < 0 || moving >= static_cast<int>(model.joints.size()) || locked.size() != model.joints.size()) {
    throw std::invalid_argument("lock_all_joints_but: joint index or locked positions of the wrong size");
  }
  RobotModel out = model;
  out.num_dofs = 0;
  out.dof_joints.clear();
  for (size_t j = 0; j < out.joints.size(); ++j) {
    Joint& joint = out.joints[j];
    if (!joint.moves()) continue;
    if (static_cast<int>(j) == moving) {
      joint.dof_index = out.num_dofs++;
      out.dof_joints.push_back(static_cast<int>(j));
      continue;
    }
    joint.parent_from_joint = joint.parent_from_joint * joint_motion(joint, locked[j]);
    joint.type = JointType::Fixed;
    joint.dof_index = -1;
    joint.mimic_joint.clear();
  }
  return out;
}

SingleDofDynamics single_dof_dynamics(const RobotModel& model, const Eigen::Isometry3d& world_from_root,
                                      const Eigen::Vector3d& gravity, const std::map<std::string, double>& mass_scale) {
  int moving = -1;
  for (size_t j = 0; j < model.joints.size(); ++j) {
    if (!model.joints[j].moves()) continue;
    if (moving >= 0) throw InputError(model.source_path + ": expected a single moving joint, found several");
    moving = static_cast<int>(j);
  }
  if (moving < 0) throw InputError(model.source_path + ": expected one moving joint, found none");
  const Joint& joint = model.joints[moving];
  if (joint.type != JointType::Revolute && joint.type != JointType::Continuous) {
    throw InputError(model.source_path + ": joint '" + joint.name + "': expected revolute or continuous");
  }
  SingleDofDynamics d;
  d.axis_joint = joint.axis;
  d.gravity_mps2 = gravity;
  // Frames at q = 0.
  std::vector<Eigen::Isometry3d> poses;
  forward_kinematics(model, world_from_root, Eigen::VectorXd::Zero(model.num_dofs), poses);
  const Eigen::Isometry3d world_from_joint = poses[joint.child_link];
  d.world_from_joint0 = world_from_joint.linear();
  const Eigen::Isometry3d joint_from_world = world_from_joint.inverse();

  // Links downstream of the moving joint: in depth-first order they are child_link .. the end of its subtree.
  std::vector<bool> downstream(model.links.size(), false);
  downstream[joint.child_link] = true;
  for (size_t j = moving + 1; j < model.joints.size(); ++j) {
    if (downstream[model.joints[j].parent_link]) downstream[model.joints[j].child_link] = true;
  }
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_joint = Eigen::Matrix3d::Zero();  // about the joint origin, joint frame
  for (size_t l = 0; l < model.links.size(); ++l) {
    if (!downstream[l]) continue;
    const Inertial& in = model.links[l].inertial;
    double scale = 1.0;
    if (auto it = mass_scale.find(model.links[l].name); it != mass_scale.end()) scale = it->second;
    const Eigen::Isometry3d joint_from_com = joint_from_world * poses[l] * in.link_from_com;
    const Eigen::Vector3d r = joint_from_com.translation();
    const Eigen::Matrix3d rot = joint_from_com.linear();
    const double m = in.mass_kg * scale;
    d.mass_kg += m;
    first_moment += m * r;
    inertia_joint += scale * rot * in.inertia_kgm2 * rot.transpose() +
                     m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  if (d.mass_kg <= 0.0) throw InputError(model.source_path + ": the moving part has no mass");
  d.com_joint_m = first_moment / d.mass_kg;
  d.inertia_kgm2 = joint.axis.dot(inertia_joint * joint.axis);
  const Eigen::Vector3d a = joint.axis, c = d.com_joint_m;
  const Eigen::Vector3d u = d.world_from_joint0 * (c - a * a.dot(c)), v = d.world_from_joint0 * a.cross(c);
  const Eigen::Vector3d a_w = d.world_from_joint0 * a;
  d.gravity_cos_Nm = d.mass_kg * a_w.dot(u.cross(gravity));
  d.gravity_sin_Nm = d.mass_kg * a_w.dot(v.cross(gravity));
  d.height_cos_J = -d.mass_kg * gravity.dot(u);
  d.height_sin_J = -d.mass_kg * gravity.dot(v);
  return d;
}

void Rk4SingleDof::step(double dt, double tau) {
  const double q0 = q_rad, v0 = qd_rad_s;
  const double a1 = accel(q0, tau);
  const double q2 = q0 + 0.5 * dt * v0, v2 = v0 + 0.5 * dt * a1;
  const double a2 = accel(q2, tau);
  const double q3 = q0 + 0.5 * dt * v2, v3 = v0 + 0.5 * dt * a2;
  const double a3 = accel(q3, tau);
  const double q4 = q0 + dt * v3, v4 = v0 + dt * a3;
  const double a4 = accel(q4, tau);
  q_rad = q0 + dt / 6.0 * (v0 + 2.0 * v2 + 2.0 * v3 + v4);
  qd_rad_s = v0 + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

double Rk4SingleDof::energy_J() const {
  return 0.5 * dyn_.inertia_kgm2 * qd_rad_s * qd_rad_s + dyn_.potential_energy_J(q_rad);
}

}  // namespace phd::physics
