// SPDX-License-Identifier: BSD-3-Clause
// DynWBC: the WBLC quadratic programme of the paper, eq. 15-22, rebuilt every tick.
//
// Variables  x = [ delta (nv) ; F_r (3 k) ; xdd_c (3 k) ]   (k contact points, world-frame forces)
//
//   minimise    F_r' W_r F_r + xdd_c' W_c xdd_c + delta' W_q delta                        (15)
//   subject to  U F_r >= 0        friction pyramid, |F_x|, |F_y| <= mu F_z per point        (16)
//               0 <= F_z <= F_z_max                                                          (17)
//               xdd_c = J_c qdd + Jdot_c qdot                                                (18)
//               S_f (M qdd + h - J_c' F_r) = 0    the 6 unactuated (floating-base) rows      (19)
//               qdd = qdd_WBC + delta                                                        (20)
//               tau_min <= tau_WBC = S (M qdd + h - J_c' F_r) <= tau_max                     (22)
//   (qdd is substituted with eq. 20; qdd_WBC comes from eq. 21 or 23, see wbc_laws.h.)
//   W_q = w_qdd I, W_r = diag(w_t, w_t, w_n) per point, W_c = w_c I; the QP's H = 2 diag(W_q,W_r,W_c).
//   Contact normal: world +z (flat ground). Optional rigid_contacts adds xdd_c = 0 as equalities
//   (hard no-slip contacts; then torque limits can make the problem infeasible, which the soft
//   paper formulation never is: F_r = 0, tau = 0, delta = -qdd_WBC - M^-1 h is always feasible).
//   Sizes at DRACO's: nv = 16, k = 4 -> 40 variables, 18 equalities, 24 + 20 inequalities
//   (28 variables and 6 equalities with eliminate_contact_accelerations).
//
// Each solve is warm-started from the last optimal tick's active set (QpWarmStart; same optimum).
// Output tau_WBC [n] and F_r. A failed solve (infeasible, invalid numbers, iteration cap) is reported
// (status, message, failure counters) and the last good torque and forces are held (zero torque
// before the first success); it never throws for bad numbers. Inconsistent sizes (a wiring bug)
// throw std::invalid_argument.
#pragma once

#include <Eigen/Dense>
#include <string>

#include "controllers/floating_base_state.h"
#include "controllers/qp_solver.h"

namespace phd::ctrl {

struct DynWbcParams {
  double qdd_weight = 100.0;                   // w_qdd on delta (1/(rad/s^2)^2 units), > 0
  double tangential_force_weight = 1.0;        // w_t on F_x, F_y [1/N^2], > 0
  double normal_force_weight = 0.01;           // w_n on F_z [1/N^2], > 0
  double contact_acceleration_weight = 1000.0; // w_c on xdd_c [1/(m/s^2)^2], > 0
  double friction_coefficient = 0.5;           // mu of the pyramid, > 0 (paper 0.3-0.7)
  double normal_force_max_N = 500.0;           // F_z_max, > 0
  double torque_min_Nm = -100.0;               // tau_min of eq. 22, same for every joint
  double torque_max_Nm = 100.0;                // tau_max, > torque_min_Nm
  bool rigid_contacts = false;                 // add xdd_c = 0 (not in the paper)
  // Substitute eq. 18 into eq. 15 instead of carrying xdd_c as variables: x = [delta; F_r] (nv + 3k),
  // H_dd = 2 (W_q + J_c' W_c J_c), f_d = 2 J_c' W_c (J_c qdd_WBC + Jdot_c qdot), 6 equalities. Same
  // optimum (the QP objective then lacks the constant w_c |J_c qdd_WBC + Jdot_c qdot|^2, added back
  // in DynWbcResult::objective); a smaller, faster QP.
  bool eliminate_contact_accelerations = false;
  // Throws std::invalid_argument naming the field; zero or negative weights make the QP non-convex.
  void validate() const;
};

struct DynWbcResult {
  Eigen::VectorXd tau_wbc_Nm;        // [n] joint torques (held on failure)
  Eigen::VectorXd contact_forces_N;  // [3k] world-frame forces, point by point (held on failure)
  Eigen::VectorXd contact_accelerations_mps2;  // [3k] xdd_c of the solution
  Eigen::VectorXd delta_qdd;         // [nv] correction of eq. 20
  Eigen::VectorXd qdd;               // [nv] qdd_WBC + delta
  QpStatus status = QpStatus::InvalidInput;  // of this tick's solve
  std::string message;               // the solver's reason when not Optimal
  bool held = false;                 // true when this tick's outputs are the last good ones
  long failures_total = 0;           // failed solves since construction/reset
  int failures_consecutive = 0;
  int iterations = 0;                // active-set changes
  int active_constraints = 0;        // active inequalities
  double objective = 0.0;            // value of eq. 15 at the optimum (= the QP's 1/2 x'Hx)
  double solve_time_s = 0.0;         // wall-clock of build + solve (diagnostics only, not data)
};

class DynWbc {
 public:
  explicit DynWbc(const DynWbcParams& params = {});
  // qdd_wbc [nv]: eq. 21/23 target. Uses state.M, h, contacts (J, Jdot_qdot), qdot.
  const DynWbcResult& solve(const FloatingBaseState& state, const Eigen::VectorXd& qdd_wbc);
  const DynWbcResult& result() const { return result_; }
  const QpProblem& problem() const { return qp_; }  // the last QP built (tests, diagnostics)
  const DynWbcParams& params() const { return params_; }
  void reset();  // forget the held torque and the failure counters

 private:
  void resize(int nv, int n_contacts);
  DynWbcParams params_;
  QpSolver solver_;
  QpProblem qp_;
  QpResult qp_result_;
  QpWarmStart warm_;          // last optimal tick's active set: the next solve tries it first
  DynWbcResult result_;
  Eigen::MatrixXd Jc_;        // [3k x nv] stacked contact Jacobians
  Eigen::VectorXd Jc_dot_qdot_;
  Eigen::VectorXd tmp_nv_, c_;  // c = J_c qdd_WBC + Jdot_c qdot
  int nv_ = -1, k_ = -1;
  bool have_good_ = false;
};

}  // namespace phd::ctrl
