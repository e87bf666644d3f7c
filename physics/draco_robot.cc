#include "physics/draco_robot.h"

#include <algorithm>
#include <limits>

#include "physics/errors.h"
#include "physics/kinematics.h"

namespace phd::physics::draco {

std::vector<std::string> leg_joint_names(const std::string& side) {
  return {side + "_hip_yaw", side + "_hip_roll", side + "_hip_pitch", side + "_knee", side + "_ankle"};
}

std::shared_ptr<const RobotModel> load(const std::string& urdf_path, bool load_meshes) {
  UrdfLoadOptions opt;
  opt.load_meshes = load_meshes;
  auto model = std::make_shared<RobotModel>(load_urdf(urdf_path, opt));
  if (model->num_dofs != 10) {
    throw InputError(urdf_path + ": expected the DRACO layout with 10 actuated joints, found " +
                     std::to_string(model->num_dofs));
  }
  for (const char* side : {"l", "r"}) {
    for (const auto& name : leg_joint_names(side)) {
      const Joint& joint = model->joints[model->require_joint(name, urdf_path)];
      if (joint.type != JointType::Revolute && joint.type != JointType::Continuous) {
        throw InputError(urdf_path + ": joint '" + name + "' is " +
                         (joint.type == JointType::Prismatic ? "prismatic" : "fixed") +
                         ": DRACO's leg joints must be revolute (or continuous)");
      }
    }
    model->require_link(std::string(side) + "_foot", urdf_path);
  }
  model->require_link("torso", urdf_path);
  return model;
}

std::vector<double> armature_kgm2(const RobotModel& model) {
  std::vector<double> a(model.num_dofs, kHipArmature_kgm2);
  for (int d = 0; d < model.num_dofs; ++d) {
    const std::string& name = model.joints[model.dof_joints[d]].name;
    if (name.size() >= 5 && name.compare(name.size() - 5, 5, "ankle") == 0) a[d] = kAnkleArmature_kgm2;
  }
  return a;
}

namespace {

Eigen::VectorXd stance(const RobotModel& model, double hip_pitch, double knee) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_dofs);
  for (const char* side : {"l", "r"}) {
    const auto names = leg_joint_names(side);
    const double values[5] = {0.0, 0.0, hip_pitch, knee, -(hip_pitch + knee)};
    for (int k = 0; k < 5; ++k) q[model.joints[model.require_joint(names[k], "draco")].dof_index] = values[k];
  }
  return q;
}

}  // namespace

Eigen::Vector3d com_over_feet(const RobotModel& model, const Eigen::VectorXd& q) {
  std::vector<Eigen::Isometry3d> poses;
  forward_kinematics(model, standing_root_pose(model, q), q, poses);
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  for (size_t l = 0; l < model.links.size(); ++l) {
    com += model.links[l].inertial.mass_kg * (poses[l] * model.links[l].inertial.link_from_com.translation());
  }
  return com / model.total_mass_kg();
}

Eigen::VectorXd nominal_joint_positions(const RobotModel& model, double knee) {
  // Bisection on the hip pitch: the COM's x over the feet is monotonic in it on [-knee, 0].
  double lo = -knee, hi = 0.0;
  const double f_lo = com_over_feet(model, stance(model, lo, knee)).x();
  const double f_hi = com_over_feet(model, stance(model, hi, knee)).x();
  if (!(f_lo * f_hi < 0.0)) {
    throw InputError(model.source_path + ": no hip pitch puts the COM over the feet at knee " + std::to_string(knee));
  }
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double f = com_over_feet(model, stance(model, mid, knee)).x();
    if ((f < 0.0) == (f_lo < 0.0)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return stance(model, 0.5 * (lo + hi), knee);
}

std::vector<ContactPointSpec> contact_points() {
  return {{"left_toe", "l_foot", {kToeX_m, 0.0, -kSoleDepth_m}},
          {"left_heel", "l_foot", {kHeelX_m, 0.0, -kSoleDepth_m}},
          {"right_toe", "r_foot", {kToeX_m, 0.0, -kSoleDepth_m}},
          {"right_heel", "r_foot", {kHeelX_m, 0.0, -kSoleDepth_m}}};
}

std::vector<TaskFrameSpec> task_frames() {
  Eigen::Isometry3d sole = Eigen::Isometry3d::Identity();
  sole.translation() = Eigen::Vector3d((kToeX_m + kHeelX_m) / 2.0, 0.0, -kSoleDepth_m);
  return {{"torso", "torso", Eigen::Isometry3d::Identity()}, {"left_foot", "l_foot", sole}, {"right_foot", "r_foot", sole}};
}

Eigen::Isometry3d standing_root_pose(const RobotModel& model, const Eigen::VectorXd& q, double clearance_m) {
  std::vector<Eigen::Isometry3d> poses;
  forward_kinematics(model, Eigen::Isometry3d::Identity(), q, poses);
  double z_min = std::numeric_limits<double>::infinity();
  for (const auto& c : contact_points()) {
    z_min = std::min(z_min, (poses[model.link_index(c.link)] * c.position_link_m).z());
  }
  Eigen::Vector3d mid = Eigen::Vector3d::Zero();
  for (const auto& f : task_frames()) {
    if (f.name == "torso") continue;
    mid += 0.5 * (poses[model.link_index(f.link)] * f.link_from_frame).translation();
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(-mid.x(), -mid.y(), clearance_m - z_min);
  return t;
}

ControlModelOptions control_model_options(const RobotModel& model) {
  ControlModelOptions o;
  o.armature_kgm2 = armature_kgm2(model);
  o.armature_model = ArmatureModel::ChildLinkInertia;
  o.frames = task_frames();
  o.contacts = contact_points();
  return o;
}

BodyOptions body_options(const RobotModel& model, const Eigen::Isometry3d& world_from_root) {
  BodyOptions o;
  o.fixed_base = false;
  o.world_from_root = world_from_root;
  o.collisions = true;
  o.self_collision = false;
  o.joint_limits = true;
  o.armature_kgm2 = armature_kgm2(model);
  return o;
}

}  // namespace phd::physics::draco
