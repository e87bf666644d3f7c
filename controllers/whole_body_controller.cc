// SPDX-License-Identifier: BSD-3-Clause
#include "controllers/whole_body_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "controllers/small_dense.h"

namespace phd::ctrl {
namespace {

// Rotation vector of R_des R' (world frame), angle in [0, pi].
Eigen::Vector3d orientation_error(const Eigen::Quaterniond& q_des, const Eigen::Quaterniond& q) {
  Eigen::Quaterniond e = q_des.normalized() * q.normalized().conjugate();
  if (e.w() < 0.0) e.coeffs() = -e.coeffs();
  const Eigen::Vector3d v = e.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;  // small-angle limit
  return (2.0 * std::atan2(s, e.w()) / s) * v;
}

template <class Fn>
void prefixed(const std::string& prefix, Fn fn) {
  try {
    fn();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(prefix + "." + e.what());
  }
}

}  // namespace

void TaskGains::validate(const std::string& where) const {
  if (!(std::isfinite(kp_per_s2) && kp_per_s2 >= 0.0)) {
    throw std::invalid_argument(where + ".kp_per_s2: expected a finite number >= 0, got " + std::to_string(kp_per_s2));
  }
  if (!(std::isfinite(kd_per_s) && kd_per_s >= 0.0)) {
    throw std::invalid_argument(where + ".kd_per_s: expected a finite number >= 0, got " + std::to_string(kd_per_s));
  }
}

void WbcParams::validate(int n_joints) const {
  if (n_joints < 1) throw std::invalid_argument("n_joints: expected >= 1, got " + std::to_string(n_joints));
  prefixed("kin", [&] { kin.validate(); });
  com_gains.validate("com_gains");
  torso_gains.validate("torso_gains");
  posture_gains.validate("posture_gains");
  prefixed("dyn", [&] { dyn.validate(); });
  acceleration_law.validate(n_joints, "acceleration_law", true);
  torque_law.validate(n_joints, "torque_law", false);
  prefixed("mdd", [&] { mdd.validate(); });
  if (!(output_torque_limit_Nm > 0.0)) {
    throw std::invalid_argument("output_torque_limit_Nm: expected a number > 0 (inf: no clip), got " +
                                std::to_string(output_torque_limit_Nm));
  }
}

WbcParams WbcParams::defaults(int n_joints) {
  WbcParams p;
  p.acceleration_law = JointLawParams::uniform_pd(n_joints, 100.0, 20.0);
  p.torque_law = JointLawParams::uniform_pd(n_joints, 100.0, 10.0);
  return p;
}

WholeBodyController::WholeBodyController(const WbcParams& params, int n_joints)
    : params_(params), n_(n_joints), kin_((params.validate(n_joints), params.kin)), dyn_(params.dyn) {
  MassDependentDampingParams mp = params_.mdd;
  if (params_.torque_law.type == JointLawType::MassDependentDamping) mp.zeta = params_.torque_law.mdd_zeta;
  mdd_ = MassDependentDamping(mp);
  const int nv = 6 + n_;
  if (params_.com_task) tasks_.push_back({"com", Eigen::MatrixXd::Zero(3, nv), Eigen::VectorXd::Zero(3),
                                          Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)});
  if (params_.torso_task) tasks_.push_back({"torso", Eigen::MatrixXd::Zero(3, nv), Eigen::VectorXd::Zero(3),
                                            Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)});
  if (params_.posture_task) {
    KinTask t{"posture", Eigen::MatrixXd::Zero(n_, nv), Eigen::VectorXd::Zero(n_), Eigen::VectorXd::Zero(n_),
              Eigen::VectorXd::Zero(n_), Eigen::VectorXd::Zero(n_)};
    t.J.rightCols(n_).setIdentity();
    tasks_.push_back(std::move(t));
  }
  Je_ = Eigen::MatrixXd::Zero(n_, nv);
  Je_.rightCols(n_).setIdentity();
  K_ = Eigen::MatrixXd::Zero(n_, n_);
  for (int j = 0; j < n_ && params_.torque_law.type == JointLawType::MassDependentDamping; ++j) {
    K_(j, j) = params_.torque_law.pd[j].k_Nm_per_rad;
  }
  out_.damping_matrix = Eigen::MatrixXd::Zero(n_, n_);
  dq0_ = Eigen::VectorXd::Zero(nv);
}

void WholeBodyController::reset() {
  have_prev_ = false;
  dyn_.reset();
  out_.damping_matrix.setZero();
}

// Least squares J_b a = rhs_ (J_b = J_c's base columns) into base_x_. Full column rank and
// cond(J_b'J_b) <= 1e6 by the trace bound (both feet down): the normal equations through a Cholesky
// factor, J_b'J_b = L L' (about 1e-10 relative accuracy). Else false, and the pivoted QR decides.
bool WholeBodyController::base_normal_equations() {
  const auto Jb = Jc_.leftCols<6>();
  if (Jb.rows() < 6) return false;
  base_gram_.setZero(6, 6);
  gram_tn_add(base_gram_, Jb);
  if (!cholesky_lower(base_gram_, base_l_)) return false;
  invert_lower_in_place(base_l_);
  if (!(1.0 / base_l_.squaredNorm() > 1e-6 * base_gram_.trace())) return false;  // 1/tr(G^-1) vs tr(G)
  base_y_.noalias() = Jb.transpose() * rhs_;
  base_x_.noalias() = base_l_.triangularView<Eigen::Lower>() * base_y_;               // L^-1 J_b' rhs
  base_y_.noalias() = base_l_.triangularView<Eigen::Lower>().transpose() * base_x_;  // L^-T L^-1 J_b' rhs
  base_x_ = base_y_;
  return true;
}

// The same by a column-pivoted QR (any rank; a rank-deficient J_b gives the basic solution).
void WholeBodyController::base_pivoted_qr() {
  base_qr_.compute(Jc_.leftCols<6>());
  // base_qr_.solve(rhs_) without its temporaries (Eigen's reflector products allocate), step by step as
  // Eigen does it: x = P [R11^-1 (Q' rhs)_1; 0] over the QR's nonzero pivots, with
  // Q' = H_{r-1} .. H_0 and H_k = I - tau_k v_k v_k', v_k = [1; the QR's column k below the diagonal].
  const Eigen::Index rank = base_qr_.nonzeroPivots();
  const Eigen::MatrixXd& qr = base_qr_.matrixQR();
  for (Eigen::Index k = 0; k < rank; ++k) {
    const double tau = base_qr_.hCoeffs()[k];
    const Eigen::Index len = qr.rows() - k - 1;
    if (tau == 0.0) continue;
    const double w = tau * (rhs_[k] + qr.col(k).tail(len).dot(rhs_.tail(len)));
    rhs_[k] -= w;
    rhs_.tail(len) -= w * qr.col(k).tail(len);
  }
  base_x_.setZero(6);
  if (rank > 0) {
    base_qr_.matrixQR().topLeftCorner(rank, rank).triangularView<Eigen::Upper>().solveInPlace(rhs_.head(rank));
    for (Eigen::Index i = 0; i < rank; ++i) base_x_[base_qr_.colsPermutation().indices()[i]] = rhs_[i];
  }
}

const WbcOutput& WholeBodyController::update(const FloatingBaseState& s, const WbcReferences& refs) {
  const int nv = 6 + n_;
  auto bad = [](const std::string& what) { throw std::invalid_argument("WholeBodyController: " + what); };
  if (s.n_joints() != n_ || s.nv() != nv) {
    bad("state has " + std::to_string(s.n_joints()) + " joints and nv = " + std::to_string(s.nv()) +
        ", expected " + std::to_string(n_) + " and " + std::to_string(nv));
  }
  if (s.J_com.rows() != 3 || s.J_com.cols() != nv) bad("J_com must be [3 x nv]");
  const int k = static_cast<int>(s.contacts.size());
  for (const PointJacobian& c : s.contacts) {
    if (c.J.rows() != 3 || c.J.cols() != nv) bad("contact '" + c.name + "': J must be [3 x nv]");
  }
  const Eigen::VectorXd& qdot = s.qdot;
  const auto qd_j = qdot.tail(n_);

  // Contact constraint rows (see the header: a link's point pair is rotated into 5 rows, the
  // identically zero 6th dropped).
  // A pair qualifies when its two points are distinct and e'(J_a - J_b) vanishes (to 1e-9 of |J_a| +
  // |J_b|), i.e. the link is rigid in the model given; anything else keeps its 3 rows per point.
  pair_of_.assign(k, -1);
  int rows = 3 * k;
  for (int a = 0; a < k; ++a) {
    const PointJacobian& pa = s.contacts[a];
    int same = 0, other = -1;
    for (int b = 0; b < k; ++b) {
      if (b != a && pa.link >= 0 && s.contacts[b].link == pa.link) {
        ++same;
        other = b;
      }
    }
    if (same != 1 || other < a) continue;  // (the test is symmetric: each pair once, from its first point)
    const PointJacobian& pb = s.contacts[other];
    const Eigen::Vector3d d = pa.position_world_m - pb.position_world_m;
    if (!(d.norm() > 1e-9)) continue;
    Jdiff_.noalias() = pa.J - pb.J;
    row_.noalias() = d.normalized().transpose() * Jdiff_;
    const double along = row_.norm();
    if (!(along <= 1e-9 * (pa.J.norm() + pb.J.norm()))) continue;
    pair_of_[a] = other;
    pair_of_[other] = a;
    --rows;
  }
  Jc_.resize(rows, nv);
  Jc_dot_qdot_.resize(rows);
  {
    const double h = std::sqrt(0.5);
    int r = 0;
    for (int a = 0; a < k; ++a) {
      const PointJacobian& pa = s.contacts[a];
      const int b = pair_of_[a];
      if (b < 0) {
        Jc_.middleRows(r, 3) = pa.J;
        Jc_dot_qdot_.segment<3>(r) = pa.Jdot_qdot;
        r += 3;
      } else if (a < b) {
        const PointJacobian& pb = s.contacts[b];
        const Eigen::Vector3d e = (pa.position_world_m - pb.position_world_m).normalized();
        const Eigen::Vector3d u1 = e.unitOrthogonal(), u2 = e.cross(u1);
        Jc_.middleRows(r, 3) = h * (pa.J + pb.J);
        Jc_dot_qdot_.segment<3>(r) = h * (pa.Jdot_qdot + pb.Jdot_qdot);
        Jdiff_.noalias() = pa.J - pb.J;
        row_.noalias() = u1.transpose() * Jdiff_;
        Jc_.row(r + 3) = h * row_;
        row_.noalias() = u2.transpose() * Jdiff_;
        Jc_.row(r + 4) = h * row_;
        Jc_dot_qdot_[r + 3] = h * u1.dot(pa.Jdot_qdot - pb.Jdot_qdot);
        Jc_dot_qdot_[r + 4] = h * u2.dot(pa.Jdot_qdot - pb.Jdot_qdot);
        r += 5;
      }
    }
  }

  // 1. Tasks.
  std::size_t ti = 0;
  if (params_.com_task) {
    KinTask& t = tasks_[ti++];
    const TaskGains& g = params_.com_gains;
    t.J = s.J_com;
    t.Jdot_qdot = s.Jdot_qdot_com;
    t.error = refs.com_position_m - s.com_world_m;
    t.xd_des = refs.com_velocity_mps;
    t.xdd_cmd = refs.com_acceleration_mps2 + g.kp_per_s2 * t.error + g.kd_per_s * (refs.com_velocity_mps - s.com_velocity_mps);
  }
  if (params_.torso_task) {
    KinTask& t = tasks_[ti++];
    const TaskGains& g = params_.torso_gains;
    Eigen::Quaterniond q_now;
    if (params_.torso_frame.empty()) {
      const Eigen::Matrix3d R = s.world_from_base.linear();
      t.J.setZero();
      t.J.leftCols<3>() = R;
      t.Jdot_qdot.setZero();  // d/dt(R w_b) = R wdot_b, since Rdot w_b = R (w_b x w_b) = 0
      q_now = Eigen::Quaterniond(R);
    } else {
      const FrameJacobian* f = nullptr;
      for (const FrameJacobian& fr : s.frames) {
        if (fr.name == params_.torso_frame) f = &fr;
      }
      if (f == nullptr) bad("torso_frame '" + params_.torso_frame + "' is not among the state's frames");
      if (f->J.rows() != 6 || f->J.cols() != nv) bad("frame '" + f->name + "': J must be [6 x nv]");
      t.J = f->J.topRows<3>();
      t.Jdot_qdot = f->Jdot_qdot.head<3>();
      q_now = Eigen::Quaterniond(f->world_from_frame.linear());
    }
    t.error = orientation_error(refs.torso_orientation, q_now);
    t.xd_des = refs.torso_angular_velocity_radps;
    const Eigen::Vector3d w_now = t.J * qdot;
    t.xdd_cmd = refs.torso_angular_acceleration_radps2 + g.kp_per_s2 * t.error +
                g.kd_per_s * (refs.torso_angular_velocity_radps - w_now);
  }
  if (params_.posture_task) {
    KinTask& t = tasks_[ti++];
    const TaskGains& g = params_.posture_gains;
    if (refs.posture_rad.size() != n_) bad("references.posture_rad must have n_joints entries");
    t.error = refs.posture_rad - s.q_joints;
    if (refs.posture_velocity_radps.size() == n_) {
      t.xd_des = refs.posture_velocity_radps;
    } else if (refs.posture_velocity_radps.size() == 0) {
      t.xd_des.setZero();
    } else {
      bad("references.posture_velocity_radps must be empty or have n_joints entries");
    }
    if (refs.posture_acceleration_radps2.size() == n_) {
      t.xdd_cmd = refs.posture_acceleration_radps2;
    } else if (refs.posture_acceleration_radps2.size() == 0) {
      t.xdd_cmd.setZero();
    } else {
      bad("references.posture_acceleration_radps2 must be empty or have n_joints entries");
    }
    t.xdd_cmd += g.kp_per_s2 * t.error;
    t.xdd_cmd += g.kd_per_s * (t.xd_des - qd_j);
  }

  // KinWBC.
  // Start of the recursion: the previous targets expressed at the current state (FromPrevious), the
  // base target as a displacement in the current base frame [rotation vector; translation].
  dq0_.setZero();
  if (params_.q_des_integration == QdesIntegration::FromPrevious && have_prev_) {
    const Eigen::Matrix3d R = s.world_from_base.linear();
    dq0_.head<3>() = orientation_error(Eigen::Quaterniond(R.transpose() * base_target_.linear()),
                                       Eigen::Quaterniond::Identity());
    dq0_.segment<3>(3) = R.transpose() * (base_target_.translation() - s.world_from_base.translation());
    dq0_.tail(n_) = out_.q_des_rad - s.q_joints;
  }
  kin_.compute(Jc_, Jc_dot_qdot_, qdot, std::span<const KinTask>(tasks_.data(), tasks_.size()), dq0_, kin_out_);
  out_.q_des_rad = s.q_joints + kin_out_.delta_q.tail(n_);
  out_.qd_des_radps = kin_out_.qd.tail(n_);
  out_.qdd_des = kin_out_.qdd;
  out_.task_rank = kin_out_.task_rank;
  {
    const Eigen::Vector3d w = kin_out_.delta_q.head<3>();
    const double a = w.norm();
    base_target_ = s.world_from_base;
    base_target_.translation() += s.world_from_base.linear() * kin_out_.delta_q.segment<3>(3);
    if (a > 0.0) base_target_.linear() = s.world_from_base.linear() * Eigen::AngleAxisd(a, w / a).toRotationMatrix();
  }
  have_prev_ = true;

  dq_ = out_.q_des_rad - s.q_joints;
  dqd_ = out_.qd_des_radps - qd_j;

  // 2. Acceleration law (eq. 21 / 23).
  joint_law_feedback(params_.acceleration_law, dq_, dqd_, spring_, damping_);
  out_.qdd_wbc = out_.qdd_des;
  out_.qdd_wbc.tail(n_) += spring_;
  out_.qdd_wbc.tail(n_) += damping_;
  if (params_.contact_consistent_base_feedback && k > 0) {
    fb_ = spring_ + damping_;
    rhs_.noalias() = -Jc_.rightCols(n_) * fb_;
    if (!base_normal_equations()) base_pivoted_qr();
    out_.qdd_wbc.head<6>() += base_x_;
  }

  // 3. DynWBC.
  const DynWbcResult& d = dyn_.solve(s, out_.qdd_wbc);
  out_.tau_wbc_Nm = d.tau_wbc_Nm;
  out_.contact_forces_N = d.contact_forces_N;
  out_.qp_status = d.status;
  out_.torque_held = d.held;
  out_.qp_failures_total = d.failures_total;
  out_.qp_iterations = d.iterations;
  out_.qp_objective = d.objective;
  out_.qp_solve_time_s = d.solve_time_s;

  // 4. Low level (eq. 25).
  joint_law_feedback(params_.torque_law, dq_, dqd_, out_.tau_ll_spring_Nm, out_.tau_ll_damping_Nm);
  out_.damping_failed = false;
  if (params_.torque_law.type == JointLawType::MassDependentDamping) {
    if (!mdd_.compute(s.M, Jc_, Je_, K_, out_.damping_matrix)) out_.damping_failed = true;
    out_.tau_ll_damping_Nm.noalias() = out_.damping_matrix * dqd_;
  }
  out_.tau_act_Nm = out_.tau_wbc_Nm + out_.tau_ll_spring_Nm + out_.tau_ll_damping_Nm;
  if (std::isfinite(params_.output_torque_limit_Nm)) {
    const double L = params_.output_torque_limit_Nm;
    out_.tau_act_Nm = out_.tau_act_Nm.cwiseMax(-L).cwiseMin(L);
  }
  return out_;
}

}  // namespace phd::ctrl
