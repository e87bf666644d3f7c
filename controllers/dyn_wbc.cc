// SPDX-License-Identifier: BSD-3-Clause
#include "controllers/dyn_wbc.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "controllers/small_dense.h"

namespace phd::ctrl {
namespace {

void require_positive(double v, const char* field, const char* why) {
  if (!(std::isfinite(v) && v > 0.0)) {
    throw std::invalid_argument(std::string(field) + ": expected a finite number > 0 (" + why + "), got " +
                                std::to_string(v));
  }
}

}  // namespace

void DynWbcParams::validate() const {
  const char* convex = "a zero or negative weight makes the QP non-convex";
  require_positive(qdd_weight, "qdd_weight", convex);
  require_positive(tangential_force_weight, "tangential_force_weight", convex);
  require_positive(normal_force_weight, "normal_force_weight", convex);
  require_positive(contact_acceleration_weight, "contact_acceleration_weight", convex);
  require_positive(friction_coefficient, "friction_coefficient", "Coulomb friction coefficient");
  require_positive(normal_force_max_N, "normal_force_max_N", "upper bound of the normal force");
  if (!std::isfinite(torque_min_Nm)) {
    throw std::invalid_argument("torque_min_Nm: expected a finite number, got " + std::to_string(torque_min_Nm));
  }
  if (!(std::isfinite(torque_max_Nm) && torque_max_Nm > torque_min_Nm)) {
    throw std::invalid_argument("torque_max_Nm: expected a finite number > torque_min_Nm (" +
                                std::to_string(torque_min_Nm) + "), got " + std::to_string(torque_max_Nm));
  }
}

DynWbc::DynWbc(const DynWbcParams& params) : params_(params) { params_.validate(); }

void DynWbc::reset() {
  have_good_ = false;
  warm_.clear();
  nv_ = -1;
  k_ = -1;
  result_ = DynWbcResult{};
}

// Sizes and the constant parts of the QP: H, the U/bound rows, the -I and I blocks.
void DynWbc::resize(int nv, int k) {
  nv_ = nv;
  k_ = k;
  const bool red = params_.eliminate_contact_accelerations;
  const int n = nv - 6;
  const int nx = nv + (red ? 3 : 6) * k;
  const int iF = nv, iA = nv + 3 * k;
  const int m_acc = red ? 0 : 3 * k;  // rows of eq. 18
  const int m_eq = m_acc + 6 + (params_.rigid_contacts ? 3 * k : 0);
  const int m_in = 6 * k + 2 * n;
  qp_.H.setZero(nx, nx);
  qp_.H.diagonal().head(nv).setConstant(2.0 * params_.qdd_weight);
  for (int c = 0; c < k; ++c) {
    qp_.H(iF + 3 * c + 0, iF + 3 * c + 0) = 2.0 * params_.tangential_force_weight;
    qp_.H(iF + 3 * c + 1, iF + 3 * c + 1) = 2.0 * params_.tangential_force_weight;
    qp_.H(iF + 3 * c + 2, iF + 3 * c + 2) = 2.0 * params_.normal_force_weight;
  }
  if (!red) qp_.H.diagonal().tail(3 * k).setConstant(2.0 * params_.contact_acceleration_weight);
  qp_.f.setZero(nx);
  qp_.A_eq.setZero(m_eq, nx);
  qp_.b_eq.setZero(m_eq);
  if (!red) {
    // (18): [J_c 0 -I] x = -(J_c qdd_WBC + Jdot_c qdot)
    qp_.A_eq.block(0, iA, 3 * k, 3 * k) = -Eigen::MatrixXd::Identity(3 * k, 3 * k);
    if (params_.rigid_contacts) qp_.A_eq.block(3 * k + 6, iA, 3 * k, 3 * k).setIdentity();
  }
  qp_.A_in.setZero(m_in, nx);
  qp_.b_in.setZero(m_in);
  const double mu = params_.friction_coefficient;
  for (int c = 0; c < k; ++c) {
    const int r = 6 * c, x = iF + 3 * c, y = x + 1, z = x + 2;
    qp_.A_in(r + 0, z) = 1.0;  // F_z >= 0
    qp_.A_in(r + 1, z) = -1.0; qp_.b_in(r + 1) = -params_.normal_force_max_N;  // F_z <= F_z_max
    qp_.A_in(r + 2, z) = mu; qp_.A_in(r + 2, x) = -1.0;  // mu F_z - F_x >= 0
    qp_.A_in(r + 3, z) = mu; qp_.A_in(r + 3, x) = 1.0;   // mu F_z + F_x >= 0
    qp_.A_in(r + 4, z) = mu; qp_.A_in(r + 4, y) = -1.0;
    qp_.A_in(r + 5, z) = mu; qp_.A_in(r + 5, y) = 1.0;
  }
  Jc_.setZero(3 * k, nv);
  Jc_dot_qdot_.setZero(3 * k);
  tmp_nv_.setZero(nv);
  c_.setZero(3 * k);
  result_.tau_wbc_Nm.setZero(n);
  result_.contact_forces_N.setZero(3 * k);
  result_.contact_accelerations_mps2.setZero(3 * k);
  result_.delta_qdd.setZero(nv);
  result_.qdd.setZero(nv);
  qp_result_.x.setZero(nx);
  qp_result_.lambda_eq.setZero(m_eq);
  qp_result_.lambda_in.setZero(m_in);
  qp_result_.active_set.reserve(m_in);
  warm_.clear();
  warm_.active_in.reserve(m_in);
  have_good_ = false;
}

const DynWbcResult& DynWbc::solve(const FloatingBaseState& s, const Eigen::VectorXd& qdd_wbc) {
  const auto t0 = std::chrono::steady_clock::now();
  const int nv = s.nv();
  const int k = static_cast<int>(s.contacts.size());
  const int n = nv - 6;
  auto bad = [](const std::string& what) { throw std::invalid_argument("DynWbc: " + what); };
  if (n < 0) bad("qdot must have nv = 6 + n entries");
  if (s.M.rows() != nv || s.M.cols() != nv) bad("M must be [nv x nv]");
  if (s.h.size() != nv) bad("h must have nv entries");
  if (qdd_wbc.size() != nv) bad("qdd_wbc must have nv entries");
  for (const PointJacobian& c : s.contacts) {
    if (c.J.rows() != 3 || c.J.cols() != nv) bad("contact '" + c.name + "': J must be [3 x nv]");
  }
  if (nv != nv_ || k != k_) resize(nv, k);
  const bool red = params_.eliminate_contact_accelerations;
  const double wc = params_.contact_acceleration_weight;

  const int iF = nv;
  for (int c = 0; c < k; ++c) {
    Jc_.middleRows(3 * c, 3) = s.contacts[c].J;
    Jc_dot_qdot_.segment<3>(3 * c) = s.contacts[c].Jdot_qdot;
  }
  c_.noalias() = Jc_ * qdd_wbc;
  c_ += Jc_dot_qdot_;
  int row = 0;
  if (!red) {
    // (18)
    qp_.A_eq.block(0, 0, 3 * k, nv) = Jc_;
    qp_.b_eq.head(3 * k) = -c_;
    row = 3 * k;
  } else {
    // (18) substituted: w_c |J_c delta + c|^2 -> H_dd += 2 w_c J_c'J_c, f_d = 2 w_c J_c' c.
    auto Hdd = qp_.H.topLeftCorner(nv, nv);
    Hdd.setZero();
    gram_tn_add(Hdd, Jc_, 2.0 * wc);
    Hdd.diagonal().array() += 2.0 * params_.qdd_weight;
    qp_.f.head(nv).noalias() = (2.0 * wc) * Jc_.transpose() * c_;
    if (params_.rigid_contacts) {
      qp_.A_eq.block(6, 0, 3 * k, nv) = Jc_;
      qp_.b_eq.segment(6, 3 * k) = -c_;
    }
  }
  // (19) floating-base rows: [M_f  -J_cf'  0] x = -(M_f qdd_WBC + h_f)
  tmp_nv_.noalias() = s.M * qdd_wbc;
  tmp_nv_ += s.h;  // M qdd_WBC + h
  qp_.A_eq.block(row, 0, 6, nv) = s.M.topRows(6);
  qp_.A_eq.block(row, iF, 6, 3 * k) = -Jc_.leftCols(6).transpose();
  qp_.b_eq.segment<6>(row) = -tmp_nv_.head<6>();
  // (22) tau = M_j (qdd_WBC + delta) + h_j - J_cj' F:
  //   tau_max - tau >= 0:  [-M_j   J_cj'  0] x >= M_j qdd_WBC + h_j - tau_max
  //   tau - tau_min >= 0:  [ M_j  -J_cj'  0] x >= tau_min - M_j qdd_WBC - h_j
  const int r0 = 6 * k;
  qp_.A_in.block(r0, 0, n, nv) = -s.M.bottomRows(n);
  qp_.A_in.block(r0, iF, n, 3 * k) = Jc_.rightCols(n).transpose();
  qp_.b_in.segment(r0, n).array() = tmp_nv_.tail(n).array() - params_.torque_max_Nm;
  qp_.A_in.block(r0 + n, 0, n, nv) = s.M.bottomRows(n);
  qp_.A_in.block(r0 + n, iF, n, 3 * k) = -Jc_.rightCols(n).transpose();
  qp_.b_in.segment(r0 + n, n).array() = params_.torque_min_Nm - tmp_nv_.tail(n).array();

  // Warm start from the previous tick's active set: same optimum, fewer active-set changes.
  solver_.solve(qp_, qp_result_, &warm_);
  if (qp_result_.status == QpStatus::Optimal) warm_.active_in = qp_result_.active_set;
  DynWbcResult& r = result_;
  r.status = qp_result_.status;
  r.iterations = qp_result_.iterations;
  if (qp_result_.status == QpStatus::Optimal && qp_result_.x.allFinite()) {
    const auto& x = qp_result_.x;
    r.delta_qdd = x.head(nv);
    r.qdd = qdd_wbc + r.delta_qdd;
    r.contact_forces_N = x.segment(iF, 3 * k);
    if (red) {
      r.contact_accelerations_mps2.noalias() = Jc_ * r.qdd;
      r.contact_accelerations_mps2 += Jc_dot_qdot_;
      r.objective = qp_result_.objective + wc * c_.squaredNorm();
    } else {
      r.contact_accelerations_mps2 = x.segment(nv + 3 * k, 3 * k);
      r.objective = qp_result_.objective;
    }
    // tau = S (M qdd + h - J_c' F)
    tmp_nv_.noalias() = s.M * r.qdd;
    tmp_nv_ += s.h;
    tmp_nv_.noalias() -= Jc_.transpose() * r.contact_forces_N;
    r.tau_wbc_Nm = tmp_nv_.tail(n);
    r.active_constraints = qp_result_.active_constraints;
    r.message.clear();
    r.held = false;
    r.failures_consecutive = 0;
    have_good_ = true;
  } else {
    // Hold the last good torque and forces (zero before the first success).
    if (qp_result_.status == QpStatus::Optimal) r.status = QpStatus::NumericalError;
    r.message = qp_result_.message;
    r.held = true;
    ++r.failures_total;
    ++r.failures_consecutive;
    r.active_constraints = 0;
    if (!have_good_) {
      r.tau_wbc_Nm.setZero();
      r.contact_forces_N.setZero();
    }
  }
  r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace phd::ctrl
