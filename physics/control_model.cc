// SPDX-License-Identifier: BSD-3-Clause
#include "physics/control_model.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "physics/dart_model.h"
#include "physics/mujoco_model.h"
#include "physics/world.h"

namespace phd::physics {

void ControlModelOptions::validate(const RobotModel& model) const {
  if (!armature_kgm2.empty() && static_cast<int>(armature_kgm2.size()) != model.num_dofs) {
    throw std::invalid_argument("armature_kgm2: expected " + std::to_string(model.num_dofs) + " values, got " +
                                std::to_string(armature_kgm2.size()));
  }
  for (double a : armature_kgm2) {
    if (!(std::isfinite(a) && a >= 0.0)) throw std::invalid_argument("armature_kgm2: expected values >= 0 kg m^2");
  }
  if (!gravity_mps2.allFinite()) throw std::invalid_argument("gravity_mps2: expected finite numbers");
  // Each named item's link must exist and its name be unique among its kind (frames, contacts).
  auto check_items = [&](const auto& items, const std::string& kind) {
    for (size_t i = 0; i < items.size(); ++i) {
      const auto& it = items[i];
      if (model.link_index(it.link) < 0) {
        throw std::invalid_argument(kind + "." + it.name + ".link: no link '" + it.link + "'");
      }
      for (size_t j = 0; j < i; ++j) {
        if (items[j].name == it.name) throw std::invalid_argument(kind + ": the name '" + it.name + "' appears twice");
      }
    }
  };
  check_items(frames, "frames");
  check_items(contacts, "contacts");
  if (!armature_kgm2.empty() && armature_model == ArmatureModel::ChildLinkInertia) {
    for (int d = 0; d < model.num_dofs; ++d) {
      const Joint& joint = model.joints[model.dof_joints[d]];
      if (joint.type == JointType::Prismatic) {
        throw std::invalid_argument("armature_kgm2: ChildLinkInertia needs revolute joints ('" + joint.name + "')");
      }
    }
  }
}

const char* to_string(ControlModelLibrary library) {
  return library == ControlModelLibrary::Dart ? "dart" : "mujoco";
}

ControlModel::ControlModel(std::shared_ptr<const RobotModel> model, const ControlModelOptions& options)
    : model_(std::move(model)), options_(options) {
  if (!model_) throw std::invalid_argument("ControlModel: null model");
  options_.validate(*model_);
}

ControlModel::~ControlModel() = default;

void ControlModel::check_state_sizes(const Eigen::VectorXd& q_joints, const Eigen::VectorXd& qdot) const {
  if (q_joints.size() != num_dofs() || qdot.size() != nv()) {
    throw std::invalid_argument("ControlModel::set_state: expected q of size " + std::to_string(num_dofs()) +
                                " and qdot of size " + std::to_string(nv()));
  }
}

Eigen::Matrix<double, 6, 1> ControlModel::base_twist_from_world(const Eigen::Isometry3d& world_from_base,
                                                                const Eigen::Vector3d& w_world,
                                                                const Eigen::Vector3d& v_origin_world) {
  Eigen::Matrix<double, 6, 1> t;
  t.head<3>() = world_from_base.linear().transpose() * w_world;
  t.tail<3>() = world_from_base.linear().transpose() * v_origin_world;
  return t;
}

void ControlModel::set_state_from_world(const World& world, int body) {
  const Eigen::Isometry3d t = world.root_pose(body);
  world.joint_positions(body, scratch_q_);
  world.joint_velocities(body, scratch_qd_);
  scratch_qdot_.resize(nv());
  scratch_qdot_.head<6>() =
      base_twist_from_world(t, world.root_angular_velocity(body), world.root_linear_velocity(body));
  scratch_qdot_.tail(num_dofs()) = scratch_qd_;
  set_state(t, scratch_q_, scratch_qdot_);
  time_s_ = world.time_s();
}

std::unique_ptr<ControlModel> make_control_model(ControlModelLibrary library, std::shared_ptr<const RobotModel> model,
                                                 const ControlModelOptions& options) {
  if (library == ControlModelLibrary::Dart) return std::make_unique<DartRobotModel>(std::move(model), options);
  return std::make_unique<MujocoRobotModel>(std::move(model), options);
}

}  // namespace phd::physics
