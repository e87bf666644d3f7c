// SPDX-License-Identifier: BSD-3-Clause
#include "physics/world.h"

#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "physics/errors.h"

namespace phd::physics {
namespace {

btVector3 bt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

btTransform bt(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d& r = t.linear();
  btMatrix3x3 m(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2));
  return btTransform(m, bt(Eigen::Vector3d(t.translation())));
}

Eigen::Isometry3d eig(const btTransform& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btMatrix3x3& m = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = m[r][c];
  out.translation() = eig(t.getOrigin());
  return out;
}

// Principal inertial frame of a link: link_from_principal and the principal moments.
struct Principal {
  double mass_kg = 0.0;
  Eigen::Isometry3d link_from_principal = Eigen::Isometry3d::Identity();
  Eigen::Vector3d moments_kgm2 = Eigen::Vector3d::Zero();
};

Principal principal_frame(const Inertial& in, const Eigen::Matrix3d& extra_inertia_com) {
  Principal p;
  const Eigen::Matrix3d inertia = in.inertia_kgm2 + extra_inertia_com;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia);
  Eigen::Matrix3d v = solver.eigenvectors();
  if (v.determinant() < 0.0) v.col(2) = -v.col(2);
  p.moments_kgm2 = solver.eigenvalues().cwiseMax(0.0);
  p.link_from_principal = in.link_from_com;
  p.link_from_principal.linear() = in.link_from_com.linear() * v;
  return p;
}

btCollisionShape* make_shape(const Geometry& g, std::vector<std::unique_ptr<btCollisionShape>>& owned) {
  btCollisionShape* s = nullptr;
  switch (g.kind) {
    case Geometry::Kind::Box: s = new btBoxShape(bt(Eigen::Vector3d(g.box_size_m / 2.0))); break;
    case Geometry::Kind::Sphere: s = new btSphereShape(g.radius_m); break;
    case Geometry::Kind::Cylinder: s = new btCylinderShapeZ(btVector3(g.radius_m, g.radius_m, g.length_m / 2.0)); break;
    case Geometry::Kind::Mesh: {
      if (!g.mesh) throw InputError(g.mesh_path + ": mesh collision shape needs the mesh loaded");
      auto* hull = new btConvexHullShape();
      for (const auto& part : g.mesh->parts) {
        for (const auto& p : part.positions) {
          hull->addPoint(btVector3(p.x() * g.mesh_scale.x(), p.y() * g.mesh_scale.y(), p.z() * g.mesh_scale.z()), false);
        }
      }
      hull->recalcLocalAabb();
      hull->optimizeConvexHull();
      hull->setMargin(0.001);
      s = hull;
      break;
    }
  }
  owned.emplace_back(s);
  return s;
}

}  // namespace

void WorldOptions::validate() const {
  if (!(std::isfinite(dt_s) && dt_s > 0.0 && dt_s <= 0.1)) {
    throw std::invalid_argument("dt_s: expected a number in (0, 0.1] s, got " + std::to_string(dt_s));
  }
  if (!gravity_mps2.allFinite()) throw std::invalid_argument("gravity_mps2: expected finite numbers");
  if (solver_iterations < 1) throw std::invalid_argument("solver_iterations: expected >= 1");
  if (!(std::isfinite(ground_friction) && ground_friction >= 0.0)) {
    throw std::invalid_argument("ground_friction: expected a number >= 0");
  }
}

struct World::Impl {
  // Links joined by fixed joints are merged into one Bullet link (their "owner": the nearest ancestor
  // reached through a moving joint, or the root), which halves the articulated-body work of the rod
  // (rod + tip weight) and keeps Bullet's link count at the number of moving joints.
  struct Body {
    std::shared_ptr<const RobotModel> model;
    BodyOptions options;
    btMultiBody* mb = nullptr;
    std::vector<int> owner;                        // [links] owning model link of each model link
    std::vector<Eigen::Isometry3d> owner_from_link;  // [links]
    std::vector<int> bt_index;                     // [links] Bullet link index of an owner (-1: base)
    std::vector<Eigen::Isometry3d> link_from_bt;   // [links] owner link frame -> Bullet (principal) frame
    std::vector<Eigen::Isometry3d> bt_from_link;   // inverses
    std::vector<int> dof_bt_link;                  // [num_dofs] Bullet link index of each DoF
    std::vector<int> bt_owner;                     // [Bullet links + 1] owner model link; [0] is the base
    Eigen::VectorXd pending_tau;                   // [num_dofs] N m, applied at the next step
    std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
    std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
    btAlignedObjectArray<btQuaternion> scratch_q;
    btAlignedObjectArray<btVector3> scratch_m;
    bool kinematics_stale = false;                 // link world transforms need a forward pass
    // The direct step: what can make a constraint row, scratch for the articulated-body algorithm.
    struct Limit {
      int bt_link;
      double lower_rad, upper_rad;                 // as the limit constraint holds them
    };
    std::vector<Limit> limits;
    bool has_motor = false;                        // friction motors make a row every step
    bool has_gear = false;                         // so do the gears of <mimic> joints
    bool colliders_stale = false;                  // collider transforms lag a direct step
    btAlignedObjectArray<btScalar> scratch_r;
    btAlignedObjectArray<btVector3> scratch_v;
    btAlignedObjectArray<btMatrix3x3> scratch_mat;

    // world_from_bt of an owner link.
    btTransform bt_pose(int owner_link) const {
      const int i = bt_index[owner_link];
      return i < 0 ? mb->getBaseWorldTransform() : mb->getLink(i).m_cachedWorldTransform;
    }
  };

  WorldOptions options;
  double time_s = 0.0;
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::unique_ptr<btCollisionObject> ground;
  std::vector<std::unique_ptr<Body>> bodies;
  bool contact_capable = false;  // a body has collision shapes: contacts need the world's collision stages
  std::int64_t direct_steps = 0;

  Body& body(int i) {
    if (i < 0 || i >= static_cast<int>(bodies.size())) throw std::out_of_range("World: no body " + std::to_string(i));
    return *bodies[i];
  }
  const Body& body(int i) const { return const_cast<Impl*>(this)->body(i); }

  // True when btMultiBodyDynamicsWorld would make no contact and no constraint row this step: no
  // collision shapes, no friction motor, and every limited joint strictly inside its limits (a
  // btMultiBodyJointLimitConstraint adds a row only when q - lower <= 0 or upper - q <= 0).
  bool step_is_free() const {
    if (!options.direct_steps || contact_capable || !world_holds_only_ours()) return false;
    for (const auto& bp : bodies) {
      const Body& b = *bp;
      if (b.has_motor || b.has_gear || b.mb->isUsingRK4Integration() || b.mb->isPosUpdated() || b.mb->getCanSleep()) return false;
      for (const Body::Limit& l : b.limits) {
        const double q = b.mb->getJointPos(l.bt_link);
        if (!(q - l.lower_rad > 0.0) || !(l.upper_rad - q > 0.0)) return false;
      }
    }
    return true;
  }
  // What this class put into the world: anything else (added through native_world()) needs the world.
  bool world_holds_only_ours() const {
    int objects = ground ? 1 : 0, constraints = 0;
    for (const auto& bp : bodies) {
      objects += static_cast<int>(bp->colliders.size());
      constraints += static_cast<int>(bp->constraints.size());
    }
    return world->getNumCollisionObjects() == objects && world->getNumMultiBodyConstraints() == constraints &&
           world->getNumMultibodies() == static_cast<int>(bodies.size()) && world->getNumConstraints() == 0;
  }

  // One step of every body as btMultiBodyDynamicsWorld::stepSimulation(dt, 0, dt) runs it on a
  // multibody that is awake, not RK4-integrated and has no constraint row (Bullet 3.24):
  //   applyGravity                addBaseForce(g m_base), addLinkForce(j, g m_j)
  //   solveExternalForces         clearConstraintForces, computeAccelerations...(dt, not a constraint pass)
  //   (islands, solver: no rows, so no impulse and no velocity change)
  //   solveInternalConstraints    the constraint pass only if joint feedback is wanted; processDeltaVeeMultiDof2
  //   integrateMultiBodyTransforms addSplitV, stepPositionsMultiDof(dt), substractSplitV
  //   updateActivationState       checkMotionAndSleepIfRequired
  //   clearForces                 clearForcesAndTorques
  // Skipped, as they change no state of the dynamics: forwardKinematics (a cache), the predicted
  // (interpolation) transforms, AABBs, broadphase, islands, and collider transforms, brought up to
  // date before the world next steps.
  void step_directly() {
    const btScalar dt = options.dt_s;
    const btVector3 g = world->getGravity();
    const btContactSolverInfo& info = world->getSolverInfo();
    for (auto& bp : bodies) {
      Body& b = *bp;
      btMultiBody& mb = *b.mb;
      mb.addBaseForce(g * mb.getBaseMass());
      for (int j = 0; j < mb.getNumLinks(); ++j) mb.addLinkForce(j, g * mb.getLinkMass(j));
      mb.clearConstraintForces();
      mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt, b.scratch_r, b.scratch_v, b.scratch_mat, false,
                                                               info.m_jointFeedbackInWorldSpace,
                                                               info.m_jointFeedbackInJointFrame);
      if (mb.internalNeedsJointFeedback()) {
        mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt, b.scratch_r, b.scratch_v, b.scratch_mat, true,
                                                                 info.m_jointFeedbackInWorldSpace,
                                                                 info.m_jointFeedbackInJointFrame);
      }
      mb.processDeltaVeeMultiDof2();
      mb.addSplitV();
      mb.stepPositionsMultiDof(dt);
      mb.substractSplitV();
      mb.checkMotionAndSleepIfRequired(dt);
      mb.clearForcesAndTorques();
      b.colliders_stale = !b.colliders.empty();
    }
    ++direct_steps;
  }

  // Collider transforms as the world's last integration would have left them.
  void refresh_colliders() {
    for (auto& bp : bodies) {
      Body& b = *bp;
      if (!b.colliders_stale) continue;
      b.mb->updateCollisionObjectWorldTransforms(b.scratch_q, b.scratch_m);
      b.colliders_stale = false;
    }
  }

  // A <mimic> joint follows its master, q_m = multiplier q + offset: a Bullet gear constraint, one row
  // qd_m - multiplier qd = 0 solved with the step (exact for the row alone: a single row converges in one
  // solver iteration), its position error fed back at the solver's erp, which leaves only roundoff to correct
  // once the state is consistent (set_joint_state's caller sets q_m so). Unbounded impulse: the coupling is rigid.
  void add_mimic_gears(Body& b) {
    const RobotModel& model = *b.model;
    for (int d = 0; d < model.num_dofs; ++d) {
      const Joint& joint = model.joints[model.dof_joints[d]];
      if (joint.mimic_joint.empty()) continue;
      const int master = model.joint_index(joint.mimic_joint);
      if (master < 0 || !model.joints[master].moves() || !model.joints[master].mimic_joint.empty()) {
        throw std::invalid_argument("World::add_body: joint '" + joint.name + "' mimics '" + joint.mimic_joint +
                                    "', which is not a moving joint that no <mimic> drives");
      }
      const int link_m = b.dof_bt_link[d], link_master = b.dof_bt_link[model.joints[master].dof_index];
      auto c = std::make_unique<btMultiBodyGearConstraint>(b.mb, link_m, b.mb, link_master, btVector3(0, 0, 0),
                                                           btVector3(0, 0, 0), btMatrix3x3::getIdentity(),
                                                           btMatrix3x3::getIdentity());
      // Bullet's row: qd_A + ratio qd_B, position error (ratio q_B + q_A) - target.
      c->setGearRatio(-joint.mimic_multiplier);
      c->setRelativePositionTarget(joint.mimic_offset);
      c->setErp(1.0);
      c->setMaxAppliedImpulse(1e30);
      c->finalizeMultiDof();
      world->addMultiBodyConstraint(c.get());
      b.constraints.push_back(std::move(c));
      b.has_gear = true;
    }
  }

  // Link world transforms are computed on demand: stepping alone does not need them.
  void update_kinematics(Body& b) {
    b.mb->forwardKinematics(b.scratch_q, b.scratch_m);
    b.mb->updateCollisionObjectWorldTransforms(b.scratch_q, b.scratch_m);
    b.kinematics_stale = false;
    b.colliders_stale = false;
  }
  void ensure_kinematics(const Body& b) const {
    if (b.kinematics_stale) {
      Body& mb = const_cast<Body&>(b);
      mb.mb->forwardKinematics(mb.scratch_q, mb.scratch_m);
      mb.kinematics_stale = false;
    }
  }
};

World::World(const WorldOptions& options) : impl_(std::make_unique<Impl>()) {
  options.validate();
  Impl& w = *impl_;
  w.options = options;
  // Bullet's default pools hold 4096 contact manifolds and 4096 collision algorithms, ~4 MB that its
  // constructor clears: most of a World's set-up, paid by every case and sweep point. Our models touch
  // the ground at a few places (a rod: nowhere), and past a pool's end Bullet allocates from the heap.
  btDefaultCollisionConstructionInfo pools;
  pools.m_defaultMaxPersistentManifoldPoolSize = 64;
  pools.m_defaultMaxCollisionAlgorithmPoolSize = 64;
  w.config = std::make_unique<btDefaultCollisionConfiguration>(pools);
  w.dispatcher = std::make_unique<btCollisionDispatcher>(w.config.get());
  w.broadphase = std::make_unique<btDbvtBroadphase>();
  w.solver = std::make_unique<btMultiBodyConstraintSolver>();
  w.world = std::make_unique<btMultiBodyDynamicsWorld>(w.dispatcher.get(), w.broadphase.get(), w.solver.get(),
                                                       w.config.get());
  w.world->setGravity(bt(options.gravity_mps2));
  w.world->getSolverInfo().m_numIterations = options.solver_iterations;
  if (options.ground_plane) {
    auto* plane = new btStaticPlaneShape(btVector3(0, 0, 1), 0);
    w.shapes.emplace_back(plane);
    w.ground = std::make_unique<btCollisionObject>();
    w.ground->setCollisionShape(plane);
    w.ground->setFriction(options.ground_friction);
    w.ground->setRestitution(0.0);
    w.world->addCollisionObject(w.ground.get(), btBroadphaseProxy::StaticFilter,
                                btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
  }
}

World::~World() {
  Impl& w = *impl_;
  for (auto& b : w.bodies) {
    for (auto& c : b->constraints) w.world->removeMultiBodyConstraint(c.get());
    for (auto& c : b->colliders) w.world->removeCollisionObject(c.get());
    w.world->removeMultiBody(b->mb);
    delete b->mb;
  }
  if (w.ground) w.world->removeCollisionObject(w.ground.get());
}

namespace {

// Inertial of an owner link and everything fixed to it, in the owner's link frame.
Inertial composite_inertial(const RobotModel& model, const std::vector<int>& owner,
                            const std::vector<Eigen::Isometry3d>& owner_from_link, int o) {
  double mass = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (size_t l = 0; l < model.links.size(); ++l) {
    if (owner[l] != o) continue;
    const Inertial& in = model.links[l].inertial;
    mass += in.mass_kg;
    first += in.mass_kg * (owner_from_link[l] * in.link_from_com.translation());
  }
  Inertial out;
  out.mass_kg = mass;
  const Eigen::Vector3d c = mass > 0.0 ? Eigen::Vector3d(first / mass) : Eigen::Vector3d::Zero();
  out.link_from_com = Eigen::Isometry3d::Identity();
  out.link_from_com.translation() = c;
  for (size_t l = 0; l < model.links.size(); ++l) {
    if (owner[l] != o) continue;
    const Inertial& in = model.links[l].inertial;
    const Eigen::Isometry3d owner_from_com = owner_from_link[l] * in.link_from_com;
    const Eigen::Matrix3d R = owner_from_com.linear();
    const Eigen::Vector3d r = owner_from_com.translation() - c;
    out.inertia_kgm2 += R * in.inertia_kgm2 * R.transpose() +
                        in.mass_kg * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  // A single link keeps its own com frame orientation exactly.
  int count = 0, only = -1;
  for (size_t l = 0; l < model.links.size(); ++l) {
    if (owner[l] == o) {
      ++count;
      only = static_cast<int>(l);
    }
  }
  if (count == 1) return model.links[only].inertial;
  return out;
}

}  // namespace

int World::add_body(std::shared_ptr<const RobotModel> model_ptr, const BodyOptions& options) {
  if (!model_ptr) throw std::invalid_argument("World::add_body: null model");
  Impl& w = *impl_;
  const RobotModel& model = *model_ptr;
  auto body = std::make_unique<Impl::Body>();
  Impl::Body& b = *body;
  b.model = model_ptr;
  b.options = options;
  if (!options.armature_kgm2.empty() && static_cast<int>(options.armature_kgm2.size()) != model.num_dofs) {
    throw std::invalid_argument("armature_kgm2: expected " + std::to_string(model.num_dofs) + " values");
  }

  const int n_links = static_cast<int>(model.links.size());
  b.owner.assign(n_links, 0);
  b.owner_from_link.assign(n_links, Eigen::Isometry3d::Identity());
  for (const Joint& j : model.joints) {
    if (j.moves()) {
      b.owner[j.child_link] = j.child_link;
    } else {
      b.owner[j.child_link] = b.owner[j.parent_link];
      b.owner_from_link[j.child_link] = b.owner_from_link[j.parent_link] * j.parent_from_joint;
    }
  }
  b.bt_index.assign(n_links, -1);
  b.bt_owner.push_back(0);
  int n_bt = 0;
  for (int l = 1; l < n_links; ++l) {
    if (b.owner[l] == l) {
      b.bt_index[l] = n_bt++;
      b.bt_owner.push_back(l);
    }
  }

  std::vector<Principal> principal(n_links);
  b.link_from_bt.assign(n_links, Eigen::Isometry3d::Identity());
  b.bt_from_link.assign(n_links, Eigen::Isometry3d::Identity());
  for (int l = 0; l < n_links; ++l) {
    if (b.owner[l] != l) continue;
    const Inertial in = composite_inertial(model, b.owner, b.owner_from_link, l);
    Eigen::Matrix3d extra = Eigen::Matrix3d::Zero();
    const int pj = model.links[l].parent_joint;
    if (pj >= 0 && !options.armature_kgm2.empty()) {
      const double ia = options.armature_kgm2[model.joints[pj].dof_index];
      // Joint axis (child link frame) expressed in the com frame.
      const Eigen::Vector3d a = in.link_from_com.linear().transpose() * model.joints[pj].axis;
      extra = ia * a * a.transpose();
    }
    principal[l] = principal_frame(in, extra);
    principal[l].mass_kg = in.mass_kg;
    b.link_from_bt[l] = principal[l].link_from_principal;
    b.bt_from_link[l] = principal[l].link_from_principal.inverse();
  }

  b.mb = new btMultiBody(n_bt, options.fixed_base ? 0.0 : principal[0].mass_kg, bt(principal[0].moments_kgm2),
                         options.fixed_base, /*canSleep=*/false);
  b.mb->setBaseWorldTransform(bt(Eigen::Isometry3d(options.world_from_root * b.link_from_bt[0])));

  for (int j = 0; j < static_cast<int>(model.joints.size()); ++j) {
    const Joint& joint = model.joints[j];
    if (!joint.moves()) continue;
    const int child = joint.child_link, parent_owner = b.owner[joint.parent_link];
    // parent com frame -> joint frame, and this com frame -> this link frame (== joint frame at q=0).
    const Eigen::Isometry3d pcom_from_joint =
        b.bt_from_link[parent_owner] * b.owner_from_link[joint.parent_link] * joint.parent_from_joint;
    const Eigen::Isometry3d com_from_link = b.bt_from_link[child];
    const Eigen::Quaterniond rot_parent_to_this(com_from_link.linear() * pcom_from_joint.linear().transpose());
    const btQuaternion q(rot_parent_to_this.x(), rot_parent_to_this.y(), rot_parent_to_this.z(), rot_parent_to_this.w());
    const btVector3 parent_com_to_pivot = bt(Eigen::Vector3d(pcom_from_joint.translation()));
    const btVector3 pivot_to_com = bt(Eigen::Vector3d(-com_from_link.translation()));
    const double mass = principal[child].mass_kg;
    const btVector3 moments = bt(principal[child].moments_kgm2);
    const btVector3 axis = bt(Eigen::Vector3d(com_from_link.linear() * joint.axis));
    const int bt_link = b.bt_index[child], bt_parent = b.bt_index[parent_owner];
    if (joint.type == JointType::Prismatic) {
      b.mb->setupPrismatic(bt_link, mass, moments, bt_parent, q, axis, parent_com_to_pivot, pivot_to_com,
                           !options.self_collision);
    } else {
      b.mb->setupRevolute(bt_link, mass, moments, bt_parent, q, axis, parent_com_to_pivot, pivot_to_com,
                          !options.self_collision);
    }
    b.dof_bt_link.push_back(bt_link);
  }
  b.mb->finalizeMultiDof();
  b.mb->setLinearDamping(0.0);
  b.mb->setAngularDamping(0.0);
  b.mb->setMaxCoordinateVelocity(1e30);
  b.mb->setUseGyroTerm(true);
  b.mb->setCanSleep(false);
  b.mb->setHasSelfCollision(options.self_collision);
  w.world->addMultiBody(b.mb);

  for (int d = 0; d < model.num_dofs; ++d) {
    const Joint& joint = model.joints[model.dof_joints[d]];
    const int bt_link = b.dof_bt_link[d];
    if (options.joint_limits && joint.has_position_limits) {
      auto c = std::make_unique<btMultiBodyJointLimitConstraint>(b.mb, bt_link, joint.lower, joint.upper);
      b.limits.push_back({bt_link, c->getLowerBound(), c->getUpperBound()});
      w.world->addMultiBodyConstraint(c.get());
      b.constraints.push_back(std::move(c));
    }
    if (joint.friction > 0.0) {
      auto c = std::make_unique<btMultiBodyJointMotor>(b.mb, bt_link, 0.0, joint.friction * w.options.dt_s);
      b.has_motor = true;
      w.world->addMultiBodyConstraint(c.get());
      b.constraints.push_back(std::move(c));
    }
  }

  w.add_mimic_gears(b);

  if (options.collisions) {
    for (int o = 0; o < n_links; ++o) {
      if (b.owner[o] != o) continue;
      btCompoundShape* compound = nullptr;
      for (int l = 0; l < n_links; ++l) {
        if (b.owner[l] != o) continue;
        for (const CollisionShape& cs : model.links[l].collisions) {
          if (!compound) {
            compound = new btCompoundShape();
            w.shapes.emplace_back(compound);
          }
          btCollisionShape* s = make_shape(cs.geometry, w.shapes);
          compound->addChildShape(bt(Eigen::Isometry3d(b.bt_from_link[o] * b.owner_from_link[l] * cs.link_from_shape)), s);
        }
      }
      if (!compound) continue;
      auto col = std::make_unique<btMultiBodyLinkCollider>(b.mb, b.bt_index[o]);
      col->setCollisionShape(compound);
      w.contact_capable = true;
      col->setFriction(options.link_friction);
      col->setRestitution(0.0);
      col->setActivationState(DISABLE_DEACTIVATION);
      const bool is_static = o == 0 && options.fixed_base;
      const int group = is_static ? int(btBroadphaseProxy::StaticFilter) : int(btBroadphaseProxy::DefaultFilter);
      const int mask = is_static ? int(btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter)
                                 : int(btBroadphaseProxy::AllFilter);
      w.world->addCollisionObject(col.get(), group, mask);
      if (o == 0) {
        b.mb->setBaseCollider(col.get());
      } else {
        b.mb->getLink(b.bt_index[o]).m_collider = col.get();
      }
      b.colliders.push_back(std::move(col));
    }
  }
  // Bullet solves a multibody constraint (joint limit, friction motor) only in the simulation island of
  // the link's collider: a link without one would silently ignore its limits. Such links get a tiny
  // collider that collides with nothing, only to carry the island.
  if (!b.constraints.empty()) {
    for (int o = 0; o < n_links; ++o) {
      if (b.owner[o] != o) continue;
      const bool has = o == 0 ? b.mb->getBaseCollider() != nullptr : b.mb->getLink(b.bt_index[o]).m_collider != nullptr;
      if (has) continue;
      auto* dot = new btSphereShape(1e-3);
      w.shapes.emplace_back(dot);
      auto col = std::make_unique<btMultiBodyLinkCollider>(b.mb, b.bt_index[o]);
      col->setCollisionShape(dot);
      col->setActivationState(DISABLE_DEACTIVATION);
      w.world->addCollisionObject(col.get(), 0, 0);
      if (o == 0) {
        b.mb->setBaseCollider(col.get());
      } else {
        b.mb->getLink(b.bt_index[o]).m_collider = col.get();
      }
      b.colliders.push_back(std::move(col));
    }
  }
  b.pending_tau = Eigen::VectorXd::Zero(model.num_dofs);
  w.update_kinematics(b);
  w.bodies.push_back(std::move(body));
  return static_cast<int>(w.bodies.size()) - 1;
}

void World::set_link_mass(int body, int link, double mass_kg) {
  Impl::Body& b = impl_->body(body);
  const RobotModel& model = *b.model;
  const std::string where = "World::set_link_mass: ";
  if (link < 0 || link >= static_cast<int>(model.links.size())) {
    throw std::invalid_argument(where + "no link " + std::to_string(link));
  }
  if (!std::isfinite(mass_kg) || !(mass_kg > 0.0)) {
    throw std::invalid_argument(where + "link '" + model.links[link].name + "': expected a mass > 0 kg, got " +
                                std::to_string(mass_kg));
  }
  auto changed = std::make_shared<RobotModel>(model);
  Inertial& in = changed->links[link].inertial;
  if (in.mass_kg > 0.0) in.inertia_kgm2 *= mass_kg / in.mass_kg;
  in.mass_kg = mass_kg;
  const int o = b.owner[link];
  const Inertial c = composite_inertial(*changed, b.owner, b.owner_from_link, o);
  const Eigen::Isometry3d& link_from_bt = b.link_from_bt[o];
  if ((c.link_from_com.translation() - link_from_bt.translation()).norm() > 1e-12) {
    throw std::invalid_argument(where + "link '" + model.links[link].name +
                                "': the centre of mass of the links fixed to it would move");
  }
  Eigen::Matrix3d inertia = c.inertia_kgm2;  // in the com frame, plus the armature as add_body adds it
  const int pj = model.links[o].parent_joint;
  if (pj >= 0 && !b.options.armature_kgm2.empty()) {
    const Eigen::Vector3d a = c.link_from_com.linear().transpose() * model.joints[pj].axis;
    inertia += b.options.armature_kgm2[model.joints[pj].dof_index] * a * a.transpose();
  }
  // The Bullet link keeps its principal frame: the new tensor must be diagonal in it.
  const Eigen::Matrix3d v = c.link_from_com.linear().transpose() * link_from_bt.linear();
  const Eigen::Matrix3d d = v.transpose() * inertia * v;
  if ((d - Eigen::Matrix3d(d.diagonal().asDiagonal())).cwiseAbs().maxCoeff() > 1e-9 * std::max(1e-12, d.trace())) {
    throw std::invalid_argument(where + "link '" + model.links[link].name + "': its principal axes would turn");
  }
  const btVector3 moments = bt(Eigen::Vector3d(d.diagonal().cwiseMax(0.0)));
  if (o == 0) {
    if (!b.options.fixed_base) {
      b.mb->setBaseMass(c.mass_kg);
      b.mb->setBaseInertia(moments);
    }
  } else {
    btMultibodyLink& l = b.mb->getLink(b.bt_index[o]);
    l.m_mass = c.mass_kg;
    l.m_inertiaLocal = moments;
  }
  b.model = std::move(changed);
}

const RobotModel& World::model(int body) const { return *impl_->body(body).model; }
double World::time_s() const { return impl_->time_s; }
double World::dt_s() const { return impl_->options.dt_s; }
int World::num_dofs(int body) const { return impl_->body(body).model->num_dofs; }

void World::joint_positions(int body, Eigen::VectorXd& q) const {
  const auto& b = impl_->body(body);
  q.resize(b.model->num_dofs);
  for (int d = 0; d < q.size(); ++d) q[d] = b.mb->getJointPos(b.dof_bt_link[d]);
}

void World::joint_velocities(int body, Eigen::VectorXd& qd) const {
  const auto& b = impl_->body(body);
  qd.resize(b.model->num_dofs);
  for (int d = 0; d < qd.size(); ++d) qd[d] = b.mb->getJointVel(b.dof_bt_link[d]);
}

Eigen::VectorXd World::joint_positions(int body) const {
  Eigen::VectorXd q;
  joint_positions(body, q);
  return q;
}

Eigen::VectorXd World::joint_velocities(int body) const {
  Eigen::VectorXd qd;
  joint_velocities(body, qd);
  return qd;
}

void World::set_joint_state(int body, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  auto& b = impl_->body(body);
  if (q.size() != b.model->num_dofs || qd.size() != b.model->num_dofs) {
    throw std::invalid_argument("World::set_joint_state: expected vectors of size " + std::to_string(b.model->num_dofs));
  }
  for (int d = 0; d < q.size(); ++d) {
    b.mb->setJointPos(b.dof_bt_link[d], q[d]);
    b.mb->setJointVel(b.dof_bt_link[d], qd[d]);
  }
  impl_->update_kinematics(b);
}

Eigen::Isometry3d World::root_pose(int body) const {
  const auto& b = impl_->body(body);
  return eig(b.mb->getBaseWorldTransform()) * b.bt_from_link[0];
}

Eigen::Vector3d World::root_linear_velocity(int body) const {
  const auto& b = impl_->body(body);
  const Eigen::Vector3d v_com = eig(b.mb->getBaseVel());
  const Eigen::Vector3d w = eig(b.mb->getBaseOmega());
  const Eigen::Isometry3d world_from_com = eig(b.mb->getBaseWorldTransform());
  const Eigen::Vector3d r = root_pose(body).translation() - world_from_com.translation();
  return v_com + w.cross(r);
}

Eigen::Vector3d World::root_angular_velocity(int body) const { return eig(impl_->body(body).mb->getBaseOmega()); }

void World::set_root_state(int body, const Eigen::Isometry3d& world_from_root, const Eigen::Vector3d& v,
                           const Eigen::Vector3d& w) {
  auto& b = impl_->body(body);
  const Eigen::Isometry3d world_from_com = world_from_root * b.link_from_bt[0];
  b.mb->setBaseWorldTransform(bt(world_from_com));
  const Eigen::Vector3d r = world_from_com.translation() - world_from_root.translation();
  b.mb->setBaseVel(bt(Eigen::Vector3d(v + w.cross(r))));
  b.mb->setBaseOmega(bt(w));
  impl_->update_kinematics(b);
}

void World::set_joint_torques(int body, const Eigen::VectorXd& tau) {
  auto& b = impl_->body(body);
  if (tau.size() != b.model->num_dofs) {
    throw std::invalid_argument("World::set_joint_torques: expected a vector of size " + std::to_string(b.model->num_dofs));
  }
  b.pending_tau = tau;
}

void World::add_external_force(int body, int link, const Eigen::Vector3d& f, const Eigen::Vector3d& p) {
  auto& b = impl_->body(body);
  if (link < 0 || link >= static_cast<int>(b.model->links.size())) throw std::out_of_range("World: no such link");
  impl_->ensure_kinematics(b);
  const int o = b.owner[link];
  const Eigen::Vector3d com = eig(b.bt_pose(o).getOrigin());
  const btVector3 torque = bt(Eigen::Vector3d((p - com).cross(f)));
  if (b.bt_index[o] < 0) {
    b.mb->addBaseForce(bt(f));
    b.mb->addBaseTorque(torque);
  } else {
    b.mb->addLinkForce(b.bt_index[o], bt(f));
    b.mb->addLinkTorque(b.bt_index[o], torque);
  }
}

void World::step() {
  Impl& w = *impl_;
  for (auto& bp : w.bodies) {
    Impl::Body& b = *bp;
    const RobotModel& m = *b.model;
    for (int d = 0; d < m.num_dofs; ++d) {
      const int link = b.dof_bt_link[d];
      const double damping = m.joints[m.dof_joints[d]].damping;
      b.mb->addJointTorque(link, b.pending_tau[d] - damping * b.mb->getJointVel(link));
    }
  }
  if (w.step_is_free()) {
    w.step_directly();
  } else {
    w.refresh_colliders();
    w.world->stepSimulation(w.options.dt_s, 0, w.options.dt_s);
  }
  w.time_s += w.options.dt_s;
  for (auto& bp : w.bodies) {
    bp->pending_tau.setZero();
    bp->kinematics_stale = true;
  }
}

std::int64_t World::direct_steps() const { return impl_->direct_steps; }

Eigen::Isometry3d World::link_pose(int body, int link) const {
  const auto& b = impl_->body(body);
  if (link < 0 || link >= static_cast<int>(b.model->links.size())) throw std::out_of_range("World: no such link");
  impl_->ensure_kinematics(b);
  const int o = b.owner[link];
  return eig(b.bt_pose(o)) * b.bt_from_link[o] * b.owner_from_link[link];
}

void World::link_poses(int body, std::vector<Eigen::Isometry3d>& out) const {
  const auto& b = impl_->body(body);
  out.resize(b.model->links.size());
  for (size_t l = 0; l < out.size(); ++l) out[l] = link_pose(body, static_cast<int>(l));
}

Eigen::Vector3d World::center_of_mass(int body) const {
  const auto& b = impl_->body(body);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (size_t l = 0; l < b.model->links.size(); ++l) {
    const double m = b.model->links[l].inertial.mass_kg;
    sum += m * (link_pose(body, static_cast<int>(l)) * b.model->links[l].inertial.link_from_com.translation());
    mass += m;
  }
  return mass > 0.0 ? Eigen::Vector3d(sum / mass) : Eigen::Vector3d(root_pose(body).translation());
}

std::vector<ContactInfo> World::contacts(int body) const {
  const Impl& w = *impl_;
  const auto& b = w.body(body);
  std::vector<ContactInfo> out;
  const int n = w.dispatcher->getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* man = w.dispatcher->getManifoldByIndexInternal(i);
    const auto* c0 = btMultiBodyLinkCollider::upcast(man->getBody0());
    const auto* c1 = btMultiBodyLinkCollider::upcast(man->getBody1());
    const bool is0 = c0 && c0->m_multiBody == b.mb;
    const bool is1 = c1 && c1->m_multiBody == b.mb;
    if (!is0 && !is1) continue;
    if (is0 && is1) continue;  // self contact: internal, not reported
    const double sign = is0 ? 1.0 : -1.0;  // normalWorldOnB points from B toward A
    for (int p = 0; p < man->getNumContacts(); ++p) {
      const btManifoldPoint& pt = man->getContactPoint(p);
      if (pt.getDistance() > 1e-3) continue;
      ContactInfo ci;
      ci.link = b.bt_owner[(is0 ? c0->m_link : c1->m_link) + 1];
      ci.position_world_m = eig(is0 ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
      ci.normal_world = sign * eig(pt.m_normalWorldOnB);
      ci.normal_force_N = pt.m_appliedImpulse / w.options.dt_s;
      ci.force_world_N = ci.normal_force_N * ci.normal_world +
                         sign * (pt.m_appliedImpulseLateral1 * eig(pt.m_lateralFrictionDir1) +
                                 pt.m_appliedImpulseLateral2 * eig(pt.m_lateralFrictionDir2)) / w.options.dt_s;
      out.push_back(ci);
    }
  }
  return out;
}

void World::check_state(int body, double max_speed) const {
  const auto& b = impl_->body(body);
  const RobotModel& m = *b.model;
  auto fail = [&](const std::string& what, const std::string& where) {
    std::ostringstream s;
    s << "simulation diverged at t = " << impl_->time_s << " s, " << where << ": " << what;
    throw SimulationError(s.str());
  };
  for (int d = 0; d < m.num_dofs; ++d) {
    const double q = b.mb->getJointPos(b.dof_bt_link[d]);
    const double qd = b.mb->getJointVel(b.dof_bt_link[d]);
    const std::string joint = "joint '" + m.joints[m.dof_joints[d]].name + "'";
    if (!std::isfinite(q) || !std::isfinite(qd)) fail("position or velocity is not finite", joint);
    if (std::abs(qd) > max_speed) fail("speed " + std::to_string(qd) + " rad/s exceeds " + std::to_string(max_speed), joint);
  }
  if (!b.options.fixed_base) {
    const Eigen::Isometry3d t = eig(b.mb->getBaseWorldTransform());
    const Eigen::Vector3d v = eig(b.mb->getBaseVel()), w = eig(b.mb->getBaseOmega());
    const std::string where = "floating base '" + m.links[0].name + "'";
    if (!t.matrix().allFinite() || !v.allFinite() || !w.allFinite()) fail("pose or velocity is not finite", where);
    if (w.norm() > max_speed) fail("angular speed exceeds " + std::to_string(max_speed) + " rad/s", where);
  }
}

btMultiBody* World::native_body(int body) { return impl_->body(body).mb; }
btMultiBodyDynamicsWorld* World::native_world() { return impl_->world.get(); }

}  // namespace phd::physics
