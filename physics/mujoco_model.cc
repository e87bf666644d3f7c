// SPDX-License-Identifier: BSD-3-Clause
#include "physics/mujoco_model.h"

#include <stdexcept>

#include "physics/errors.h"
#include "physics/mjcf.h"

namespace phd::physics {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::string frame_site(const std::string& name) { return "frame:" + name; }
std::string contact_site(const std::string& name) { return "contact:" + name; }

}  // namespace

struct MujocoRobotModel::Impl {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int nv = 0;
  std::vector<int> mj_dof;          // [num_dofs] MuJoCo dof index of our joint DoF d
  std::vector<int> mj_qpos;         // [num_dofs] MuJoCo qpos index of our joint DoF d
  int root_body = -1;
  std::vector<int> frame_site, contact_site, frame_link, contact_link;  // [frames], [contacts]
  double total_mass_kg = 0.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // world_from_base rotation of the state
  // Scratch, sized once.
  mutable RowMajor M_mj, MT;        // [nv x nv] MuJoCo's M, then M T
  mutable RowMajor jacp, jacr;      // [3 x nv]
  mutable Eigen::VectorXd rne;      // [nv]

  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  // dst [r x nv] = src T for src [r x nv] in MuJoCo's velocity coordinates (see the header).
  template <class Src, class Dst>
  void to_ours_cols(const Src& src, Dst&& dst) const {
    dst.template leftCols<3>() = src.template middleCols<3>(3);
    dst.template middleCols<3>(3).noalias() = src.template leftCols<3>() * R;
    for (size_t j = 0; j < mj_dof.size(); ++j) dst.col(6 + j) = src.col(mj_dof[j]);
  }
};

MujocoRobotModel::MujocoRobotModel(std::shared_ptr<const RobotModel> model, const ControlModelOptions& options)
    : ControlModel(std::move(model), options), impl_(std::make_unique<Impl>()) {
  const RobotModel& rm = *model_;
  Impl& s = *impl_;
  MjcfSpec spec;
  spec.gravity_mps2 = options_.gravity_mps2;
  spec.colliders = false;
  spec.joint_damping = false;
  if (options_.armature_model == ArmatureModel::Diagonal) spec.joint_armature_kgm2 = options_.armature_kgm2;
  for (const auto& f : options_.frames) spec.sites.push_back({frame_site(f.name), rm.link_index(f.link), f.link_from_frame});
  for (const auto& c : options_.contacts) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = c.position_link_m;
    spec.sites.push_back({contact_site(c.name), rm.link_index(c.link), t});
  }
  s.m = compile_mjcf(write_mjcf(rm, spec), rm.source_path);
  s.d = mj_makeData(s.m);
  s.nv = nv();
  if (s.m->nv != s.nv) {
    throw InputError(rm.source_path + ": MuJoCo model has " + std::to_string(s.m->nv) + " DoFs, expected 6 + " +
                     std::to_string(rm.num_dofs));
  }
  s.root_body = mj_name2id(s.m, mjOBJ_BODY, mjcf_body_name(rm, 0).c_str());
  if (s.root_body < 0 || s.m->body_jntnum[s.root_body] != 1 || s.m->jnt_type[s.m->body_jntadr[s.root_body]] != mjJNT_FREE ||
      s.m->body_dofadr[s.root_body] != 0) {
    throw InputError(rm.source_path + ": MuJoCo model's root body '" + rm.links[0].name + "' has no free joint first");
  }
  for (int dof = 0; dof < rm.num_dofs; ++dof) {
    const std::string& jn = rm.joints[rm.dof_joints[dof]].name;
    const int id = mj_name2id(s.m, mjOBJ_JOINT, mjcf_joint_name(rm, rm.dof_joints[dof]).c_str());
    if (id < 0) throw InputError(rm.source_path + ": MuJoCo model has no joint '" + jn + "'");
    s.mj_dof.push_back(s.m->jnt_dofadr[id]);
    s.mj_qpos.push_back(s.m->jnt_qposadr[id]);
  }
  if (!options_.armature_kgm2.empty() && options_.armature_model == ArmatureModel::ChildLinkInertia) {
    // I_com (link frame) + a axis axis', re-diagonalised into MuJoCo's principal inertia and frame.
    for (int dof = 0; dof < rm.num_dofs; ++dof) {
      const Joint& joint = rm.joints[rm.dof_joints[dof]];
      const Inertial& in = rm.links[joint.child_link].inertial;
      const int b = mj_name2id(s.m, mjOBJ_BODY, mjcf_body_name(rm, joint.child_link).c_str());
      if (b < 0) throw InputError(rm.source_path + ": MuJoCo model has no body '" + rm.links[joint.child_link].name + "'");
      const Eigen::Matrix3d Rc = in.link_from_com.linear();
      const Eigen::Matrix3d I = Rc * in.inertia_kgm2 * Rc.transpose() +
                                options_.armature_kgm2[dof] * joint.axis * joint.axis.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
      Eigen::Matrix3d Q = eig.eigenvectors();
      if (Q.determinant() < 0.0) Q.col(2) = -Q.col(2);
      const Eigen::Quaterniond q(Q);
      const double iq[4] = {q.w(), q.x(), q.y(), q.z()};
      for (int i = 0; i < 4; ++i) s.m->body_iquat[4 * b + i] = iq[i];
      for (int i = 0; i < 3; ++i) s.m->body_inertia[3 * b + i] = eig.eigenvalues()[i];
      // A body compiled with its inertial frame equal to the body frame is flagged "same frame", and its
      // iquat is then never read (mj_local2Global): clear the flag, the frames now differ.
      s.m->body_sameframe[b] = 0;
    }
  }
  auto site_id = [&](const std::string& name) {
    const int id = mj_name2id(s.m, mjOBJ_SITE, name.c_str());
    if (id < 0) throw InputError(rm.source_path + ": MuJoCo model has no site '" + name + "'");
    return id;
  };
  for (const auto& f : options_.frames) {
    s.frame_site.push_back(site_id(frame_site(f.name)));
    s.frame_link.push_back(rm.link_index(f.link));
  }
  for (const auto& c : options_.contacts) {
    s.contact_site.push_back(site_id(contact_site(c.name)));
    s.contact_link.push_back(rm.link_index(c.link));
  }
  for (int b = 1; b < s.m->nbody; ++b) {
    s.total_mass_kg += s.m->body_mass[b];
  }
  s.M_mj.setZero(s.nv, s.nv);
  s.MT.setZero(s.nv, s.nv);
  s.jacp.setZero(3, s.nv);
  s.jacr.setZero(3, s.nv);
  s.rne.setZero(s.nv);
  set_state(Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(num_dofs()), Eigen::VectorXd::Zero(s.nv));
}

MujocoRobotModel::~MujocoRobotModel() = default;

void MujocoRobotModel::set_state(const Eigen::Isometry3d& world_from_base, const Eigen::VectorXd& q_joints,
                                 const Eigen::VectorXd& qdot) {
  check_state_sizes(q_joints, qdot);
  Impl& s = *impl_;
  s.R = world_from_base.linear();
  const Eigen::Quaterniond r(s.R);
  double* qpos = s.d->qpos;
  double* qvel = s.d->qvel;
  const Eigen::Vector3d p = world_from_base.translation();
  qpos[0] = p.x(); qpos[1] = p.y(); qpos[2] = p.z();
  qpos[3] = r.w(); qpos[4] = r.x(); qpos[5] = r.y(); qpos[6] = r.z();
  const Eigen::Vector3d v_world = s.R * qdot.segment<3>(3);
  for (int i = 0; i < 3; ++i) {
    qvel[i] = v_world[i];
    qvel[3 + i] = qdot[i];
  }
  for (int j = 0; j < num_dofs(); ++j) {
    qpos[s.mj_qpos[j]] = q_joints[j];
    qvel[s.mj_dof[j]] = qdot[6 + j];
  }
}

void MujocoRobotModel::update(ctrl::FloatingBaseState& out) const {
  Impl& s = *impl_;
  const mjModel* m = s.m;
  mjData* d = s.d;
  const int nv = s.nv;
  const int n = num_dofs();

  // qacc = Tdot qdot (the contract's qddot = 0), see the header.
  const Eigen::Map<const Eigen::Vector3d> v_world(d->qvel), w_base(d->qvel + 3);
  const Eigen::Vector3d a0 = s.R * w_base.cross(s.R.transpose() * v_world);
  for (int i = 0; i < nv; ++i) d->qacc[i] = 0.0;
  for (int i = 0; i < 3; ++i) d->qacc[i] = a0[i];
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_crb(m, d);
  mj_comVel(m, d);
  mj_rne(m, d, 1, s.rne.data());  // M_mj qacc + h_mj (armature qacc left out: qacc is 0 on every joint DoF)
  mj_rnePostConstraint(m, d);     // cacc: body accelerations for qacc (world's cacc = -gravity)
  mj_fullM(m, s.M_mj.data(), d->qM);
  const Eigen::Map<const Eigen::Vector3d> g(m->opt.gravity);

  out.time_s = time_s_;
  out.world_from_base.linear() = s.R;
  out.world_from_base.translation() = Eigen::Vector3d(d->qpos[0], d->qpos[1], d->qpos[2]);
  out.q_joints.resize(n);
  out.qdot.resize(nv);
  out.qdot.head<3>() = w_base;
  out.qdot.segment<3>(3) = s.R.transpose() * v_world;
  for (int j = 0; j < n; ++j) {
    out.q_joints[j] = d->qpos[s.mj_qpos[j]];
    out.qdot[6 + j] = d->qvel[s.mj_dof[j]];
  }
  // M = T' M_mj T, h = T' rne.
  s.to_ours_cols(s.M_mj, s.MT);
  out.M.resize(nv, nv);
  out.M.topRows<3>() = s.MT.middleRows<3>(3);
  out.M.middleRows<3>(3).noalias() = s.R.transpose() * s.MT.topRows<3>();
  out.h.resize(nv);
  out.h.head<3>() = s.rne.segment<3>(3);
  out.h.segment<3>(3).noalias() = s.R.transpose() * s.rne.head<3>();
  for (int j = 0; j < n; ++j) {
    out.M.row(6 + j) = s.MT.row(s.mj_dof[j]);
    out.h[6 + j] = s.rne[s.mj_dof[j]];
  }

  // Centre of mass, from the base's linear rows (Newton's law for the whole robot, no extra recursion):
  // the generalised momentum of v_base is R' P = R' m J_com qdot, so J_com = R M_v / m; and with
  // qddot = 0 the base rows of the dynamics give the external force, R' F = h_v, so
  // m a_com = F + m g: Jdot_qdot_com = R h_v / m + g. (Rotor inertia does not enter the linear rows.)
  const double inv_mass = 1.0 / s.total_mass_kg;
  out.J_com.resize(3, nv);
  out.J_com.noalias() = (inv_mass * s.R) * out.M.middleRows<3>(3);
  out.com_world_m = Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * s.root_body);
  out.com_velocity_mps.noalias() = out.J_com * out.qdot;
  out.Jdot_qdot_com = inv_mass * (s.R * out.h.segment<3>(3)) + g;
  double acc[6];

  out.frames.resize(options_.frames.size());
  for (size_t f = 0; f < options_.frames.size(); ++f) {
    const int site = s.frame_site[f];
    auto& fr = out.frames[f];
    fr.name = options_.frames[f].name;
    fr.link = s.frame_link[f];
    fr.world_from_frame.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->site_xmat + 9 * site);
    fr.world_from_frame.translation() = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * site);
    mj_jacSite(m, d, s.jacp.data(), s.jacr.data(), site);
    fr.J.resize(6, nv);
    s.to_ours_cols(s.jacr, fr.J.topRows<3>());
    s.to_ours_cols(s.jacp, fr.J.bottomRows<3>());
    mj_objectAcceleration(m, d, mjOBJ_SITE, site, acc, 0);
    fr.Jdot_qdot.head<3>() = Eigen::Map<const Eigen::Vector3d>(acc);
    fr.Jdot_qdot.tail<3>() = Eigen::Map<const Eigen::Vector3d>(acc + 3) + g;
  }
  out.contacts.resize(options_.contacts.size());
  for (size_t c = 0; c < options_.contacts.size(); ++c) {
    const int site = s.contact_site[c];
    auto& pc = out.contacts[c];
    pc.name = options_.contacts[c].name;
    pc.link = s.contact_link[c];
    pc.position_world_m = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * site);
    mj_jacSite(m, d, s.jacp.data(), nullptr, site);
    pc.J.resize(3, nv);
    s.to_ours_cols(s.jacp, pc.J);
    mj_objectAcceleration(m, d, mjOBJ_SITE, site, acc, 0);
    pc.Jdot_qdot = Eigen::Map<const Eigen::Vector3d>(acc + 3) + g;
  }
}

Eigen::VectorXd MujocoRobotModel::forward_dynamics(const Eigen::VectorXd& tau) const {
  if (tau.size() != num_dofs()) throw std::invalid_argument("MujocoRobotModel::forward_dynamics: tau has the wrong size");
  // MuJoCo's own route, independent of update()'s dense M and h: its sparse L'DL factor of M and its
  // bias forces at qacc = 0, qacc_mj = M_mj^-1 (S' tau - c_mj); then qddot = T^-1 (qacc_mj - Tdot qdot).
  Impl& s = *impl_;
  const mjModel* m = s.m;
  mjData* d = s.d;
  const int nv = s.nv;
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_crb(m, d);
  mj_factorM(m, d);
  mj_comVel(m, d);
  mj_rne(m, d, 0, s.rne.data());  // c_mj: Coriolis, centrifugal, gravity
  Eigen::VectorXd f = -s.rne, qacc(nv);
  for (int j = 0; j < num_dofs(); ++j) f[s.mj_dof[j]] += tau[j];
  mj_solveM(m, d, qacc.data(), f.data(), 1);
  const Eigen::Map<const Eigen::Vector3d> v_world(d->qvel), w_base(d->qvel + 3);
  const Eigen::Vector3d v_base = s.R.transpose() * v_world;
  Eigen::VectorXd qdd(nv);  // [nv] rad/s^2 (base: angular; linear m/s^2 in the base frame), joints rad/s^2
  qdd.head<3>() = qacc.segment<3>(3);
  qdd.segment<3>(3) = s.R.transpose() * qacc.head<3>() - w_base.cross(v_base);
  for (int j = 0; j < num_dofs(); ++j) qdd[6 + j] = qacc[s.mj_dof[j]];
  return qdd;
}

}  // namespace phd::physics
