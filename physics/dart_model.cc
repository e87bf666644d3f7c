// SPDX-License-Identifier: BSD-3-Clause
#include "physics/dart_model.h"

#include <filesystem>
#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/FreeJoint.hpp>
#include <dart/dynamics/Inertia.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <dart/utils/urdf/DartLoader.hpp>

#include <stdexcept>

#include "physics/errors.h"

namespace phd::physics {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

}  // namespace

// The ONE place where DART's ordering meets ours. Ours: [base 6 (DART FreeJoint: w, v in base frame);
// joints in RobotModel DoF order]; DART: its skeleton DoF order. dart_of[i] = DART index of our index i.
struct DofMap {
  std::vector<int> dart_of;   // [nv]
  std::vector<int> ours_of;   // [nv] inverse
  bool identity = true;

  void build(const RobotModel& model, const dart::dynamics::Skeleton& skel) {
    const int nv = 6 + model.num_dofs;
    dart_of.assign(nv, -1);
    ours_of.assign(nv, -1);
    const auto* root = skel.getRootJoint();
    for (int i = 0; i < 6; ++i) dart_of[i] = static_cast<int>(root->getIndexInSkeleton(i));
    for (int d = 0; d < model.num_dofs; ++d) {
      const std::string& name = model.joints[model.dof_joints[d]].name;
      const auto* joint = skel.getJoint(name);
      if (!joint || joint->getNumDofs() != 1) {
        throw InputError(model.source_path + ": DART skeleton has no 1-DoF joint '" + name + "'");
      }
      dart_of[6 + d] = static_cast<int>(joint->getIndexInSkeleton(0));
    }
    for (int i = 0; i < nv; ++i) {
      ours_of[dart_of[i]] = i;
      identity = identity && dart_of[i] == i;
    }
  }
  template <class Vec>
  void to_dart(const Eigen::VectorXd& ours, Vec& dart) const {
    for (size_t i = 0; i < dart_of.size(); ++i) dart[dart_of[i]] = ours[i];
  }
  template <class Vec>
  void to_ours(const Vec& dart, Eigen::VectorXd& ours) const {
    for (size_t i = 0; i < dart_of.size(); ++i) ours[i] = dart[dart_of[i]];
  }
};

struct DartRobotModel::Impl {
  dart::dynamics::SkeletonPtr skel;
  DofMap map;
  std::vector<dart::dynamics::BodyNode*> bodies;   // [links] by RobotModel link index
  std::vector<double> mass_kg;                     // [links]
  double total_mass_kg = 0.0;
  std::vector<int> frame_link, contact_link;
  Eigen::VectorXd dart_q, dart_dq, zero_nv;
  std::vector<Eigen::MatrixXd> body_J;             // [links] 6 x nv, origin of the link, world, our order
  std::vector<bool> needs_body_J;                  // [links] a task frame or contact point is on it
  // Per-link scratch for the mass matrix, k = the link's dependent DoFs (<= nv): fixed capacity, no
  // allocation in update().
  static constexpr int kMaxDofs = 64;
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxDofs> compact_Jv, compact_IJw;   // [3 x k]
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDofs, kMaxDofs> compact_M;  // [k x k]
};

DartRobotModel::DartRobotModel(std::shared_ptr<const RobotModel> model, const ControlModelOptions& options)
    : ControlModel(std::move(model), options), impl_(std::make_unique<Impl>()) {
  const RobotModel& m = *model_;
  Impl& s = *impl_;

  dart::utils::DartLoader loader;  // root joint: FLOATING (FreeJoint) by default
  s.skel = loader.parseSkeleton(dart::common::Uri::createFromPath(std::filesystem::absolute(m.source_path).string()));
  if (!s.skel) throw InputError(m.source_path + ": DART could not load the URDF");
  if (!dynamic_cast<dart::dynamics::FreeJoint*>(s.skel->getRootJoint())) {
    throw InputError(m.source_path + ": DART root joint is not a FreeJoint");
  }
  if (static_cast<int>(s.skel->getNumDofs()) != 6 + m.num_dofs) {
    throw InputError(m.source_path + ": DART skeleton has " + std::to_string(s.skel->getNumDofs()) +
                     " DoFs, expected 6 + " + std::to_string(m.num_dofs));
  }
  if (6 + m.num_dofs > Impl::kMaxDofs) {
    throw InputError(m.source_path + ": the control model supports at most " + std::to_string(Impl::kMaxDofs - 6) +
                     " joint DoFs, the URDF has " + std::to_string(m.num_dofs));
  }
  s.skel->setGravity(options_.gravity_mps2);
  s.map.build(m, *s.skel);

  const int n_links = static_cast<int>(m.links.size());
  s.bodies.resize(n_links);
  s.mass_kg.resize(n_links);
  for (int l = 0; l < n_links; ++l) {
    s.bodies[l] = s.skel->getBodyNode(m.links[l].name);
    if (!s.bodies[l]) throw InputError(m.source_path + ": DART skeleton has no body '" + m.links[l].name + "'");
    s.mass_kg[l] = s.bodies[l]->getMass();
    s.total_mass_kg += s.mass_kg[l];
  }
  if (!options_.armature_kgm2.empty() && options_.armature_model == ArmatureModel::ChildLinkInertia) {
    for (int d = 0; d < m.num_dofs; ++d) {
      const Joint& joint = m.joints[m.dof_joints[d]];  // revolute (validate())
      auto* bn = s.bodies[joint.child_link];
      dart::dynamics::Inertia inertia = bn->getInertia();
      // The DART body frame is the URDF link frame, in which the joint axis is given.
      inertia.setMoment(inertia.getMoment() + options_.armature_kgm2[d] * joint.axis * joint.axis.transpose());
      bn->setInertia(inertia);
    }
  }
  for (const auto& f : options_.frames) s.frame_link.push_back(m.link_index(f.link));
  for (const auto& c : options_.contacts) s.contact_link.push_back(m.link_index(c.link));
  s.dart_q = Eigen::VectorXd::Zero(nv());
  s.dart_dq = Eigen::VectorXd::Zero(nv());
  s.zero_nv = Eigen::VectorXd::Zero(nv());
  s.body_J.assign(n_links, Eigen::MatrixXd::Zero(6, nv()));
  s.needs_body_J.assign(n_links, false);
  for (int l : s.frame_link) s.needs_body_J[l] = true;
  for (int l : s.contact_link) s.needs_body_J[l] = true;
  s.skel->setPositions(s.dart_q);
  s.skel->setVelocities(s.dart_dq);
  s.skel->setAccelerations(Eigen::VectorXd::Zero(nv()));
}

DartRobotModel::~DartRobotModel() = default;

void DartRobotModel::set_state(const Eigen::Isometry3d& world_from_base, const Eigen::VectorXd& q_joints,
                               const Eigen::VectorXd& qdot) {
  Impl& s = *impl_;
  check_state_sizes(q_joints, qdot);
  const Eigen::Vector6d base = dart::dynamics::FreeJoint::convertToPositions(world_from_base);
  for (int i = 0; i < 6; ++i) s.dart_q[s.map.dart_of[i]] = base[i];
  for (int d = 0; d < num_dofs(); ++d) s.dart_q[s.map.dart_of[6 + d]] = q_joints[d];
  s.map.to_dart(qdot, s.dart_dq);
  s.skel->setPositions(s.dart_q);
  s.skel->setVelocities(s.dart_dq);
  s.skel->setAccelerations(s.zero_nv);
}

void DartRobotModel::update(ctrl::FloatingBaseState& out) const {
  Impl& s = *impl_;  // scratch only: the model state does not change
  const int n = nv();
  auto& skel = *s.skel;
  const dart::dynamics::Frame* world = dart::dynamics::Frame::World();

  out.time_s = time_s_;
  out.world_from_base = s.bodies[0]->getWorldTransform();
  out.q_joints.resize(num_dofs());
  for (int d = 0; d < num_dofs(); ++d) out.q_joints[d] = s.dart_q[s.map.dart_of[6 + d]];
  out.qdot.resize(n);
  s.map.to_ours(s.dart_dq, out.qdot);
  out.M.resize(n, n);
  out.M.setZero();
  out.h.resize(n);
  s.map.to_ours(skel.getCoriolisAndGravityForces(), out.h);
  if (!options_.armature_kgm2.empty() && options_.armature_model == ArmatureModel::Diagonal) {
    for (int d = 0; d < num_dofs(); ++d) out.M(6 + d, 6 + d) += options_.armature_kgm2[d];
  }

  // Per link: the mass matrix and COM Jacobian terms from DART's compact world Jacobians, and the
  // link-origin Jacobians (world, [angular; linear], our column order) where frames or contacts need them.
  Eigen::Vector3d com_sum = Eigen::Vector3d::Zero(), acc_sum = Eigen::Vector3d::Zero();
  out.J_com.setZero(3, n);
  // Mass matrix as the sum over links of their kinetic-energy metrics (composite-inertia identity),
  //   M = sum_l  m_l Jv_l' Jv_l + Jw_l' (R_l I_l R_l') Jw_l,
  // Jv_l: world velocity Jacobian of the link's centre of mass, Jw_l: its angular one, I_l: DART's
  // moment of inertia about the centre of mass in the link frame (armature included). Computed on the
  // compact (dependent-DoF) Jacobians: DART's own getMassMatrix() allocates and costs ~4x more.
  for (size_t l = 0; l < s.bodies.size(); ++l) {
    const auto* bn = s.bodies[l];
    const auto& Jc = bn->getWorldJacobian();
    const auto& deps = bn->getDependentGenCoordIndices();
    if (s.needs_body_J[l]) {  // full-width Jacobians only for links carrying task frames or contacts
      Eigen::MatrixXd& J = s.body_J[l];
      J.setZero();
      for (size_t k = 0; k < deps.size(); ++k) J.col(s.map.ours_of[deps[k]]) = Jc.col(k);
    }
    const Eigen::Vector3d p_com = bn->getCOM(world);
    const Eigen::Vector3d r = p_com - bn->getWorldTransform().translation();
    const int k = static_cast<int>(deps.size());
    auto& Jv = s.compact_Jv;
    auto& Iw = s.compact_IJw;
    Jv.resize(3, k);
    Iw.resize(3, k);
    Jv.noalias() = Jc.bottomRows<3>() - skew(r) * Jc.topRows<3>();
    const Eigen::Matrix3d& R = bn->getWorldTransform().linear();
    const Eigen::Matrix3d I_world = R * bn->getInertia().getMoment() * R.transpose();
    Iw.noalias() = I_world * Jc.topRows<3>();
    auto& Ml = s.compact_M;
    Ml.resize(k, k);
    // Inner dimension 3: coefficient-based products (Eigen's blocked GEMM costs more at this size).
    Ml.noalias() = s.mass_kg[l] * Jv.transpose().lazyProduct(Jv);
    Ml.noalias() += Jc.topRows<3>().transpose().lazyProduct(Iw);
    for (int b = 0; b < k; ++b) {
      const int ob = s.map.ours_of[deps[b]];
      for (int a = 0; a < k; ++a) out.M(s.map.ours_of[deps[a]], ob) += Ml(a, b);
      out.J_com.col(ob) += s.mass_kg[l] * Jv.col(b);
    }
    com_sum += s.mass_kg[l] * p_com;
    acc_sum += s.mass_kg[l] * bn->getCOMLinearAcceleration(world, world);  // qddot = 0: Jdot qdot
  }
  out.J_com /= s.total_mass_kg;
  out.com_world_m = com_sum / s.total_mass_kg;
  out.com_velocity_mps.noalias() = out.J_com * out.qdot;
  out.Jdot_qdot_com = acc_sum / s.total_mass_kg;

  // World-frame linear velocity Jacobian [3 x nv] of a point fixed in link l (offset in the link frame),
  // from the link's [angular; linear] Jacobian: v_p = v_l + w x r = v_l - [r]x w.
  // Written into dst (a [3 x nv] matrix or block) so that the tick allocates nothing.
  auto point_jacobian = [&](int l, const Eigen::Vector3d& offset, auto&& dst) {
    const Eigen::Vector3d r = s.bodies[l]->getWorldTransform().linear() * offset;
    dst = s.body_J[l].bottomRows<3>() - skew(r) * s.body_J[l].topRows<3>();
  };
  out.frames.resize(options_.frames.size());
  for (size_t f = 0; f < options_.frames.size(); ++f) {
    const auto& spec = options_.frames[f];
    const int l = s.frame_link[f];
    const auto* bn = s.bodies[l];
    auto& fr = out.frames[f];
    fr.name = spec.name;
    fr.link = l;
    fr.world_from_frame = bn->getWorldTransform() * spec.link_from_frame;
    const Eigen::Vector3d offset = spec.link_from_frame.translation();
    fr.J.resize(6, n);
    fr.J.topRows<3>() = s.body_J[l].topRows<3>();
    point_jacobian(l, offset, fr.J.bottomRows<3>());
    fr.Jdot_qdot.head<3>() = bn->getAngularAcceleration(world, world);
    fr.Jdot_qdot.tail<3>() = bn->getLinearAcceleration(offset, world, world);
  }
  out.contacts.resize(options_.contacts.size());
  for (size_t c = 0; c < options_.contacts.size(); ++c) {
    const auto& spec = options_.contacts[c];
    const int l = s.contact_link[c];
    const auto* bn = s.bodies[l];
    auto& pc = out.contacts[c];
    pc.name = spec.name;
    pc.link = l;
    pc.position_world_m = bn->getWorldTransform() * spec.position_link_m;
    pc.J.resize(3, n);
    point_jacobian(l, spec.position_link_m, pc.J);
    pc.Jdot_qdot = bn->getLinearAcceleration(spec.position_link_m, world, world);
  }
}

Eigen::VectorXd DartRobotModel::forward_dynamics(const Eigen::VectorXd& tau) const {
  const Impl& s = *impl_;
  if (tau.size() != num_dofs()) throw std::invalid_argument("DartRobotModel::forward_dynamics: tau has the wrong size");
  Eigen::VectorXd qdd(nv());
  if (!options_.armature_kgm2.empty() && options_.armature_model == ArmatureModel::Diagonal) {
    ctrl::FloatingBaseState st;
    update(st);
    Eigen::VectorXd rhs = -st.h;
    rhs.tail(num_dofs()) += tau;
    qdd = st.M.ldlt().solve(rhs);
    return qdd;
  }
  Eigen::VectorXd f = Eigen::VectorXd::Zero(nv()), ours = Eigen::VectorXd::Zero(nv());
  ours.tail(num_dofs()) = tau;
  s.map.to_dart(ours, f);
  s.skel->setForces(f);
  s.skel->computeForwardDynamics();
  s.map.to_ours(s.skel->getAccelerations(), qdd);
  s.skel->setForces(Eigen::VectorXd::Zero(nv()));
  s.skel->setAccelerations(Eigen::VectorXd::Zero(nv()));
  return qdd;
}

}  // namespace phd::physics
