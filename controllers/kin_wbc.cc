#include "controllers/kin_wbc.h"

#include <cmath>
#include <stdexcept>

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

  // Contact level.
  if (J_c.rows() > 0) {
    out.contact_rank = pinv_.compute(J_c, thr, Jpinv_);
    out.qdd.noalias() = -Jpinv_ * Jc_dot_qdot;
    N_.setIdentity();
    N_.noalias() -= Jpinv_ * J_c;
  } else {
    out.contact_rank = 0;
    out.qdd.setZero();
    N_.setIdentity();
  }

  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const KinTask& t = tasks[i];
    const Eigen::Index m = t.J.rows();
    Jpre_.resize(m, nv);
    // A selection task (each row of J a unit row e_c', e.g. joint posture) picks rows instead of
    // multiplying: J N = N's rows c, J v = v_c (the same numbers).
    const bool sel = selection_rows(t.J, sel_);
    if (sel) {
      for (Eigen::Index r = 0; r < m; ++r) Jpre_.row(r) = N_.row(sel_[r]);
    } else {
      Jpre_.noalias() = t.J * N_;
    }
    auto J_times = [&](const Eigen::VectorXd& v, Eigen::VectorXd& dst) {
      if (sel) {
        for (Eigen::Index r = 0; r < m; ++r) dst[r] -= v[sel_[r]];
      } else {
        dst.noalias() -= t.J * v;
      }
    };
    out.task_rank[i] = pinv_.compute(Jpre_, thr, Jpinv_);
    r_.resize(m);
    // Position.
    r_ = t.error;
    J_times(out.delta_q, r_);
    out.delta_q.noalias() += Jpinv_ * r_;
    // Velocity.
    r_ = t.xd_des;
    J_times(out.qd, r_);
    out.qd.noalias() += Jpinv_ * r_;
    // Acceleration.
    r_ = t.xdd_cmd - t.Jdot_qdot;
    J_times(out.qdd, r_);
    out.qdd.noalias() += Jpinv_ * r_;
    // Null space of this and all higher levels: N <- N (I - Jpre^+ Jpre) = N - Jpre^+ Jpre, because
    // N is an orthogonal projector and the columns of Jpre^+ = (J N)^+ lie in its range (N Jpre^+ =
    // Jpre^+). N stays an orthogonal projector (truncated pseudo-inverses included).
    if (i + 1 < tasks.size() && out.task_rank[i] > 0) N_.noalias() -= Jpinv_ * Jpre_;
  }
}

}  // namespace phd::ctrl
