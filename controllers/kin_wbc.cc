// SPDX-License-Identifier: BSD-3-Clause
#include "controllers/kin_wbc.h"

#include <cmath>
#include <stdexcept>

#include "controllers/small_dense.h"

namespace phd::ctrl {

void KinWbcParams::validate() const {
  if (!(std::isfinite(singular_value_threshold) && singular_value_threshold >= 0.0)) {
    throw std::invalid_argument("singular_value_threshold: expected a finite number >= 0, got " +
                                std::to_string(singular_value_threshold));
  }
}

KinWbc::KinWbc(const KinWbcParams& params) : params_(params) { params_.validate(); }

// True when every row of J is a unit row e_c' (one 1.0, zeros elsewhere); then cols[r] = c.
bool KinWbc::selection_rows(const Eigen::MatrixXd& J, std::vector<int>& cols) {
  cols.resize(J.rows());
  for (Eigen::Index r = 0; r < J.rows(); ++r) {
    int c = -1;
    for (Eigen::Index j = 0; j < J.cols(); ++j) {
      const double v = J(r, j);
      if (v == 0.0) continue;
      if (v != 1.0 || c >= 0) return false;
      c = static_cast<int>(j);
    }
    if (c < 0) return false;
    cols[r] = c;
  }
  return true;
}

void KinWbc::compute(const Eigen::MatrixXd& J_c, const Eigen::VectorXd& Jc_dot_qdot, const Eigen::VectorXd& qdot,
                     std::span<const KinTask> tasks, const Eigen::VectorXd& delta_q_init, KinWbcResult& out) {
  const Eigen::Index nv = qdot.size();
  auto bad = [](const std::string& what) { throw std::invalid_argument("KinWbc: " + what); };
  if (J_c.rows() > 0 && J_c.cols() != nv) bad("J_c must have nv columns");
  if (Jc_dot_qdot.size() != J_c.rows()) bad("Jc_dot_qdot must have J_c's row count");
  if (delta_q_init.size() != nv) bad("delta_q_init must have size nv");
  for (const KinTask& t : tasks) {
    const Eigen::Index m = t.J.rows();
    if (t.J.cols() != nv || t.Jdot_qdot.size() != m || t.error.size() != m || t.xd_des.size() != m ||
        t.xdd_cmd.size() != m) {
      bad("task '" + t.name + "': J must be [m x nv] and Jdot_qdot, error, xd_des, xdd_cmd of size m");
    }
  }
  const double thr = params_.singular_value_threshold;
  out.delta_q = delta_q_init;
  out.qd.setZero(nv);
  out.qdd.resize(nv);
  out.task_rank.resize(tasks.size());
  N_.resize(nv, nv);
  // One workspace per level (contact, then the tasks): their sizes differ, so a shared one would be
  // reallocated at every level of every tick.
  if (levels_.size() < tasks.size() + 1) levels_.resize(tasks.size() + 1);

  // Contact level.
  if (J_c.rows() > 0) {
    Level& lv = levels_[0];
    out.contact_rank = lv.pinv.compute(J_c, thr, lv.Jpinv);
    out.qdd.noalias() = -lv.Jpinv * Jc_dot_qdot;
    N_.setIdentity();
    mul_add(N_, lv.Jpinv, J_c, -1.0);
  } else {
    out.contact_rank = 0;
    out.qdd.setZero();
    N_.setIdentity();
  }

  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const KinTask& t = tasks[i];
    const Eigen::Index m = t.J.rows();
    Level& lv = levels_[i + 1];
    Eigen::MatrixXd& Jpre = lv.Jpre;
    Eigen::MatrixXd& Jpinv = lv.Jpinv;
    Eigen::VectorXd& res = lv.r;  // task-space residual
    Jpre.resize(m, nv);
    // A selection task (each row of J a unit row e_c', e.g. joint posture) picks rows instead of
    // multiplying: J N = N's rows c, J v = v_c (the same numbers).
    const bool sel = selection_rows(t.J, lv.sel);
    if (sel) {
      for (Eigen::Index r = 0; r < m; ++r) Jpre.row(r) = N_.row(lv.sel[r]);
    } else {
      Jpre.setZero();
      mul_add(Jpre, t.J, N_);
    }
    auto J_times = [&](const Eigen::VectorXd& v, Eigen::VectorXd& dst) {
      if (sel) {
        for (Eigen::Index r = 0; r < m; ++r) dst[r] -= v[lv.sel[r]];
      } else {
        dst.noalias() -= t.J * v;
      }
    };
    out.task_rank[i] = lv.pinv.compute(Jpre, thr, Jpinv);
    res.resize(m);
    // Position.
    res = t.error;
    J_times(out.delta_q, res);
    out.delta_q.noalias() += Jpinv * res;
    // Velocity.
    res = t.xd_des;
    J_times(out.qd, res);
    out.qd.noalias() += Jpinv * res;
    // Acceleration.
    res = t.xdd_cmd;
    res -= t.Jdot_qdot;
    J_times(out.qdd, res);
    out.qdd.noalias() += Jpinv * res;
    // Null space of this and all higher levels: N <- N (I - Jpre^+ Jpre) = N - Jpre^+ Jpre, because
    // N is an orthogonal projector and the columns of Jpre^+ = (J N)^+ lie in its range (N Jpre^+ =
    // Jpre^+). N stays an orthogonal projector (truncated pseudo-inverses included).
    if (i + 1 < tasks.size() && out.task_rank[i] > 0) mul_add(N_, Jpinv, Jpre, -1.0);
  }
}

}  // namespace phd::ctrl
