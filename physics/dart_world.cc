// SPDX-License-Identifier: BSD-3-Clause
#include "physics/dart_world.h"

#include <filesystem>
#include <dart/collision/dart/DARTCollisionDetector.hpp>
#include <dart/constraint/ConstraintSolver.hpp>
#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/BoxShape.hpp>
#include <dart/dynamics/FreeJoint.hpp>
#include <dart/dynamics/ShapeNode.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <dart/dynamics/WeldJoint.hpp>
#include <dart/simulation/World.hpp>
#include <dart/utils/urdf/DartLoader.hpp>

#include <stdexcept>

#include "physics/errors.h"

namespace phd::physics {

void DartWorldOptions::validate(const RobotModel& model) const {
  if (!(std::isfinite(dt_s) && dt_s > 0.0 && dt_s <= 0.1)) throw std::invalid_argument("dt_s: expected (0, 0.1] s");
  if (!gravity_mps2.allFinite()) throw std::invalid_argument("gravity_mps2: expected finite numbers");
  if (!(std::isfinite(ground_friction) && ground_friction >= 0.0)) {
    throw std::invalid_argument("ground_friction: expected a number >= 0");
  }
  if (!armature_kgm2.empty() && static_cast<int>(armature_kgm2.size()) != model.num_dofs) {
    throw std::invalid_argument("armature_kgm2: expected " + std::to_string(model.num_dofs) + " values");
  }
}

struct DartWorld::Impl {
  dart::simulation::WorldPtr world;
  dart::dynamics::SkeletonPtr robot;
  std::vector<int> dof_index;   // [num_dofs] DART DoF index of each RobotModel DoF
  Eigen::VectorXd forces;       // [DART dofs]
};

DartWorld::DartWorld(std::shared_ptr<const RobotModel> model, const DartWorldOptions& options)
    : model_(std::move(model)), impl_(std::make_unique<Impl>()) {
  if (!model_) throw std::invalid_argument("DartWorld: null model");
  const RobotModel& m = *model_;
  options.validate(m);
  Impl& s = *impl_;
  dart::utils::DartLoader loader;
  s.robot = loader.parseSkeleton(dart::common::Uri::createFromPath(std::filesystem::absolute(m.source_path).string()));
  if (!s.robot) throw InputError(m.source_path + ": DART could not load the URDF");
  for (int d = 0; d < m.num_dofs; ++d) {
    const Joint& joint = m.joints[m.dof_joints[d]];
    auto* dj = s.robot->getJoint(joint.name);
    if (!dj) throw InputError(m.source_path + ": DART skeleton has no joint '" + joint.name + "'");
    s.dof_index.push_back(static_cast<int>(dj->getIndexInSkeleton(0)));
    if (!options.armature_kgm2.empty()) {
      auto* bn = s.robot->getBodyNode(m.links[joint.child_link].name);
      dart::dynamics::Inertia inertia = bn->getInertia();
      inertia.setMoment(inertia.getMoment() + options.armature_kgm2[d] * joint.axis * joint.axis.transpose());
      bn->setInertia(inertia);
    }
  }
  for (std::size_t b = 0; b < s.robot->getNumBodyNodes(); ++b) {
    auto* bn = s.robot->getBodyNode(b);
    for (auto* shape : bn->getShapeNodesWith<dart::dynamics::DynamicsAspect>()) {
      shape->getDynamicsAspect()->setFrictionCoeff(options.ground_friction);
    }
  }

  auto ground = dart::dynamics::Skeleton::create("ground");
  auto pair = ground->createJointAndBodyNodePair<dart::dynamics::WeldJoint>();
  auto box = std::make_shared<dart::dynamics::BoxShape>(Eigen::Vector3d(20.0, 20.0, 0.2));
  auto* sn = pair.second->createShapeNodeWith<dart::dynamics::CollisionAspect, dart::dynamics::DynamicsAspect>(box);
  sn->getDynamicsAspect()->setFrictionCoeff(options.ground_friction);
  Eigen::Isometry3d down = Eigen::Isometry3d::Identity();
  down.translation().z() = -0.1;
  pair.first->setTransformFromParentBodyNode(down);

  s.world = dart::simulation::World::create("phd_dart");
  s.world->setTimeStep(options.dt_s);
  s.world->setGravity(options.gravity_mps2);
  s.world->getConstraintSolver()->setCollisionDetector(dart::collision::DARTCollisionDetector::create());
  s.world->addSkeleton(s.robot);
  s.world->addSkeleton(ground);
  s.forces = Eigen::VectorXd::Zero(s.robot->getNumDofs());
}

DartWorld::~DartWorld() = default;

void DartWorld::set_state(const Eigen::Isometry3d& world_from_root, const Eigen::VectorXd& q) {
  Impl& s = *impl_;
  if (q.size() != model_->num_dofs) throw std::invalid_argument("DartWorld::set_state: q has the wrong size");
  Eigen::VectorXd pos = Eigen::VectorXd::Zero(s.robot->getNumDofs());
  const Eigen::Vector6d base = dart::dynamics::FreeJoint::convertToPositions(world_from_root);
  for (int i = 0; i < 6; ++i) pos[s.robot->getRootJoint()->getIndexInSkeleton(i)] = base[i];
  for (int d = 0; d < q.size(); ++d) pos[s.dof_index[d]] = q[d];
  s.robot->setPositions(pos);
  s.robot->setVelocities(Eigen::VectorXd::Zero(pos.size()));
}

void DartWorld::set_joint_torques(const Eigen::VectorXd& tau) {
  Impl& s = *impl_;
  if (tau.size() != model_->num_dofs) throw std::invalid_argument("DartWorld::set_joint_torques: wrong size");
  for (int d = 0; d < tau.size(); ++d) s.forces[s.dof_index[d]] = tau[d];
}

void DartWorld::step() {
  Impl& s = *impl_;
  s.robot->setForces(s.forces);
  s.world->step();
}

double DartWorld::time_s() const { return impl_->world->getTime(); }

void DartWorld::joint_positions(Eigen::VectorXd& q) const {
  q.resize(model_->num_dofs);
  for (int d = 0; d < q.size(); ++d) q[d] = impl_->robot->getPosition(impl_->dof_index[d]);
}

void DartWorld::joint_velocities(Eigen::VectorXd& qd) const {
  qd.resize(model_->num_dofs);
  for (int d = 0; d < qd.size(); ++d) qd[d] = impl_->robot->getVelocity(impl_->dof_index[d]);
}

Eigen::Isometry3d DartWorld::root_pose() const { return impl_->robot->getRootBodyNode()->getWorldTransform(); }

int DartWorld::num_contacts() const {
  return static_cast<int>(impl_->world->getLastCollisionResult().getNumContacts());
}

}  // namespace phd::physics
