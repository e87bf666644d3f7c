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
  const std::string& master = model.joints[moving].name;
  for (size_t j = 0; j < out.joints.size(); ++j) {
    Joint& joint = out.joints[j];
    if (!joint.moves()) continue;
    if (static_cast<int>(j) == moving || joint.mimic_joint == master) {  // the joint, or one that follows it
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

int rod_dof(const RobotModel& model) {
  for (int d = 0; d < model.num_dofs; ++d) {
    if (model.joints[model.dof_joints[d]].mimic_joint.empty()) return d;
  }
  throw std::invalid_argument("rod_dof: every DoF of the model follows a <mimic>");
}

void rod_dof_positions(const RobotModel& model, double q, Eigen::VectorXd& out) {
  out.resize(model.num_dofs);
  for (int d = 0; d < model.num_dofs; ++d) {
    const Joint& j = model.joints[model.dof_joints[d]];
    out[d] = j.mimic_joint.empty() ? q : j.mimic_multiplier * q + j.mimic_offset;
  }
}

void rod_dof_velocities(const RobotModel& model, double qd, Eigen::VectorXd& out) {
  out.resize(model.num_dofs);
  for (int d = 0; d < model.num_dofs; ++d) {
    const Joint& j = model.joints[model.dof_joints[d]];
    out[d] = j.mimic_joint.empty() ? qd : j.mimic_multiplier * qd;
  }
}

namespace {

// Link motion at the rod's qd = 1 rad/s (followers at their multipliers): COM positions and velocities,
// angular velocities, world frame, from the link frames at q. Filled in place: the rod's gravity
// compensation calls it every tick, so its buffers are reused (sized once per thread).
struct UnitMotion {
  Eigen::VectorXd q;                     // [num_dofs] rad or m
  std::vector<Eigen::Isometry3d> poses;  // [links] world_from_link
  std::vector<Eigen::Vector3d> com_m, v_com, w, v_origin;  // [links] m, m/s, rad/s, m/s per rad/s of qd
};

void unit_motion(const FollowerKinematics& f, double q_rad, UnitMotion& u) {
  const RobotModel& m = f.model;
  rod_dof_positions(m, q_rad, u.q);
  forward_kinematics(m, f.world_from_root, u.q, u.poses);
  const size_t n = m.links.size();
  u.v_origin.assign(n, Eigen::Vector3d::Zero());
  u.w.assign(n, Eigen::Vector3d::Zero());
  u.com_m.assign(n, Eigen::Vector3d::Zero());
  u.v_com.assign(n, Eigen::Vector3d::Zero());
  for (size_t l = 0; l < n; ++l) {
    if (l > 0) {  // joint l - 1 is the parent joint of link l
      const Joint& j = m.joints[l - 1];
      const size_t p = static_cast<size_t>(j.parent_link);
      const Eigen::Vector3d origin = u.poses[l].translation();
      u.w[l] = u.w[p];
      u.v_origin[l] = u.v_origin[p] + u.w[p].cross(origin - u.poses[p].translation());
      if (j.moves()) {
        const double rate = j.mimic_joint.empty() ? 1.0 : j.mimic_multiplier;  // rad/s or m/s per rad/s
        const Eigen::Vector3d axis = u.poses[l].linear() * j.axis;
        if (j.type == JointType::Prismatic) {
          u.v_origin[l] += rate * axis;
        } else {
          u.w[l] += rate * axis;
        }
      }
    }
    u.com_m[l] = u.poses[l] * m.links[l].inertial.link_from_com.translation();
    u.v_com[l] = u.v_origin[l] + u.w[l].cross(u.com_m[l] - u.poses[l].translation());
  }
}

// The calling thread's buffers, filled for q.
const UnitMotion& unit_motion(const FollowerKinematics& f, double q_rad) {
  thread_local UnitMotion u;
  unit_motion(f, q_rad, u);
  return u;
}

}  // namespace

double FollowerKinematics::gravity_torque_Nm(double q_rad) const {
  const UnitMotion& u = unit_motion(*this, q_rad);
  double tau = 0.0;
  for (size_t l = 0; l < model.links.size(); ++l) tau += mass_kg[l] * gravity_mps2.dot(u.v_com[l]);
  return tau;
}

double FollowerKinematics::effective_inertia_kgm2(double q_rad) const {
  const UnitMotion& u = unit_motion(*this, q_rad);
  double J = 0.0;
  for (size_t l = 0; l < model.links.size(); ++l) {
    const Inertial& in = model.links[l].inertial;
    const Eigen::Matrix3d R = u.poses[l].linear() * in.link_from_com.linear();
    const Eigen::Matrix3d I_world = inertia_scale[l] * R * in.inertia_kgm2 * R.transpose();
    J += mass_kg[l] * u.v_com[l].squaredNorm() + u.w[l].dot(I_world * u.w[l]);
  }
  return J;
}

double FollowerKinematics::potential_energy_J(double q_rad) const {
  const UnitMotion& at_q = unit_motion(*this, q_rad);
  double V = 0.0;
  for (size_t l = 0; l < model.links.size(); ++l) V -= mass_kg[l] * gravity_mps2.dot(at_q.com_m[l] - com_at_zero_m[l]);
  return V;
}

namespace {

// The rod's joint with <mimic> followers: inertia, gravity and energy through FollowerKinematics.
SingleDofDynamics follower_dynamics(const RobotModel& model, int moving, const Eigen::Isometry3d& world_from_root,
                                    const Eigen::Vector3d& gravity, const std::map<std::string, double>& mass_scale,
                                    double q_ref_rad) {
  auto f = std::make_shared<FollowerKinematics>();
  f->model = model;
  f->world_from_root = world_from_root;
  f->gravity_mps2 = gravity;
  f->mass_kg.resize(model.links.size());
  f->inertia_scale.assign(model.links.size(), 1.0);
  for (size_t l = 0; l < model.links.size(); ++l) {
    if (auto it = mass_scale.find(model.links[l].name); it != mass_scale.end()) f->inertia_scale[l] = it->second;
    f->mass_kg[l] = model.links[l].inertial.mass_kg * f->inertia_scale[l];
  }
  const Joint& joint = model.joints[moving];
  SingleDofDynamics d;
  d.axis_joint = joint.axis;
  d.gravity_mps2 = gravity;
  UnitMotion u0;
  unit_motion(*f, 0.0, u0);
  f->com_at_zero_m = u0.com_m;
  d.world_from_joint0 = u0.poses[joint.child_link].linear();
  const Eigen::Isometry3d joint_from_world = u0.poses[joint.child_link].inverse();
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  for (size_t l = 0; l < model.links.size(); ++l) {
    if (u0.v_com[l].isZero(0.0) && u0.w[l].isZero(0.0)) continue;  // not moved by the joint or a follower
    d.mass_kg += f->mass_kg[l];
    first_moment += f->mass_kg[l] * (joint_from_world * u0.com_m[l]);
  }
  if (d.mass_kg <= 0.0) throw InputError(model.source_path + ": the moving part has no mass");
  d.com_joint_m = first_moment / d.mass_kg;
  d.inertia_kgm2 = f->effective_inertia_kgm2(q_ref_rad);
  if (!(d.inertia_kgm2 > 0.0)) throw InputError(model.source_path + ": joint '" + joint.name + "' moves no inertia");
  d.followers = std::move(f);
  return d;
}

}  // namespace

SingleDofDynamics single_dof_dynamics(const RobotModel& model, const Eigen::Isometry3d& world_from_root,
                                      const Eigen::Vector3d& gravity, const std::map<std::string, double>& mass_scale,
                                      double q_ref_rad) {
  int moving = -1;
  bool followed = false;
  for (size_t j = 0; j < model.joints.size(); ++j) {
    if (!model.joints[j].moves() || !model.joints[j].mimic_joint.empty()) continue;
    if (moving >= 0) throw InputError(model.source_path + ": expected a single moving joint, found several");
    moving = static_cast<int>(j);
  }
  if (moving < 0) throw InputError(model.source_path + ": expected one moving joint, found none");
  for (const Joint& j : model.joints) {
    if (!j.moves() || j.mimic_joint.empty()) continue;
    if (j.mimic_joint != model.joints[moving].name) {
      throw InputError(model.source_path + ": expected a single moving joint, found several (joint '" + j.name +
                       "' follows '" + j.mimic_joint + "', which does not move)");
    }
    followed = true;
  }
  const Joint& joint = model.joints[moving];
  if (joint.type != JointType::Revolute && joint.type != JointType::Continuous) {
    throw InputError(model.source_path + ": joint '" + joint.name + "': expected revolute or continuous");
  }
  if (followed) return follower_dynamics(model, moving, world_from_root, gravity, mass_scale, q_ref_rad);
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

Rk4SingleDof::Rk4SingleDof(const SingleDofDynamics& dyn) : dyn_(dyn) {
  if (dyn_.followers) {
    throw std::invalid_argument("Rk4SingleDof: <mimic> joints follow the joint (J_eff varies with q), not one rigid body");
  }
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
