// SPDX-License-Identifier: BSD-3-Clause
#include "physics/mujoco_world.h"

#include <cmath>
#include <stdexcept>

#include "physics/errors.h"
#include "physics/mjcf.h"

namespace phd::physics {

void MujocoWorldOptions::validate(const RobotModel& model) const {
  if (!(std::isfinite(dt_s) && dt_s > 0.0 && dt_s <= 0.1)) throw std::invalid_argument("dt_s: expected (0, 0.1] s");
  if (!gravity_mps2.allFinite()) throw std::invalid_argument("gravity_mps2: expected finite numbers");
  if (!(std::isfinite(ground_friction) && ground_friction >= 0.0)) {
    throw std::invalid_argument("ground_friction: expected a number >= 0");
  }
  if (!armature_kgm2.empty() && static_cast<int>(armature_kgm2.size()) != model.num_dofs) {
    throw std::invalid_argument("armature_kgm2: expected " + std::to_string(model.num_dofs) + " values");
  }
}

std::string mjcf_from_model(const RobotModel& model, const MujocoWorldOptions& o) {
  MjcfSpec spec;
  spec.dt_s = o.dt_s;
  spec.gravity_mps2 = o.gravity_mps2;
  spec.joint_armature_kgm2 = o.armature_kgm2;
  spec.colliders = true;
  spec.ground_friction = o.ground_friction;
  return write_mjcf(model, spec);
}

struct MujocoWorld::Impl {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::vector<int> qpos_adr, dof_adr;  // [num_dofs]
  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

MujocoWorld::MujocoWorld(std::shared_ptr<const RobotModel> model, const MujocoWorldOptions& options)
    : model_(std::move(model)), impl_(std::make_unique<Impl>()) {
  if (!model_) throw std::invalid_argument("MujocoWorld: null model");
  options.validate(*model_);
  const std::string xml = mjcf_from_model(*model_, options);
  impl_->m = compile_mjcf(xml, model_->source_path);
  impl_->d = mj_makeData(impl_->m);
  for (int dof = 0; dof < model_->num_dofs; ++dof) {
    const std::string& jn = model_->joints[model_->dof_joints[dof]].name;
    const int id = mj_name2id(impl_->m, mjOBJ_JOINT, mjcf_joint_name(*model_, model_->dof_joints[dof]).c_str());
    if (id < 0) throw InputError(model_->source_path + ": MuJoCo model has no joint '" + jn + "'");
    impl_->qpos_adr.push_back(impl_->m->jnt_qposadr[id]);
    impl_->dof_adr.push_back(impl_->m->jnt_dofadr[id]);
  }
}

MujocoWorld::~MujocoWorld() = default;

void MujocoWorld::set_state(const Eigen::Isometry3d& t, const Eigen::VectorXd& q) {
  if (q.size() != model_->num_dofs) throw std::invalid_argument("MujocoWorld::set_state: q has the wrong size");
  Impl& s = *impl_;
  mj_resetData(s.m, s.d);
  const Eigen::Quaterniond r(t.linear());
  const double root[7] = {t.translation().x(), t.translation().y(), t.translation().z(), r.w(), r.x(), r.y(), r.z()};
  for (int i = 0; i < 7; ++i) s.d->qpos[i] = root[i];
  for (int dof = 0; dof < q.size(); ++dof) s.d->qpos[s.qpos_adr[dof]] = q[dof];
  mj_forward(s.m, s.d);
}

void MujocoWorld::set_joint_torques(const Eigen::VectorXd& tau) {
  if (tau.size() != model_->num_dofs) throw std::invalid_argument("MujocoWorld::set_joint_torques: wrong size");
  for (int dof = 0; dof < tau.size(); ++dof) impl_->d->qfrc_applied[impl_->dof_adr[dof]] = tau[dof];
}

void MujocoWorld::step() { mj_step(impl_->m, impl_->d); }
double MujocoWorld::time_s() const { return impl_->d->time; }

void MujocoWorld::joint_positions(Eigen::VectorXd& q) const {
  q.resize(model_->num_dofs);
  for (int dof = 0; dof < q.size(); ++dof) q[dof] = impl_->d->qpos[impl_->qpos_adr[dof]];
}

void MujocoWorld::joint_velocities(Eigen::VectorXd& qd) const {
  qd.resize(model_->num_dofs);
  for (int dof = 0; dof < qd.size(); ++dof) qd[dof] = impl_->d->qvel[impl_->dof_adr[dof]];
}

Eigen::Isometry3d MujocoWorld::root_pose() const {
  const double* p = impl_->d->qpos;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  t.linear() = Eigen::Quaterniond(p[3], p[4], p[5], p[6]).normalized().toRotationMatrix();
  return t;
}

int MujocoWorld::num_contacts() const { return impl_->d->ncon; }

}  // namespace phd::physics
