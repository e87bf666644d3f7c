// SPDX-License-Identifier: BSD-3-Clause
// KinWBC: prioritised inverse kinematics of the WBLC (paper Section IV, Fig. 3; Kim et al., WBLC).
//
// Contact constraint first, then the tasks in the order given (e.g. centre of mass, torso
// orientation, joint posture), each projected into the null space of all higher ones:
//
//   N_0 = I - J_c^+ J_c                        (I without contacts)
//   dq_0 = dq_init,  qd_0 = 0,  qdd_0 = J_c^+ (-Jdot_c qdot)
//   for task i = 1..T, with J_i|pre = J_i N_{i-1}:
//     dq_i  = dq_{i-1}  + J_i|pre^+ (e_i       - J_i dq_{i-1})
//     qd_i  = qd_{i-1}  + J_i|pre^+ (xd_i^des  - J_i qd_{i-1})
//     qdd_i = qdd_{i-1} + J_i|pre^+ (xdd_i^cmd - Jdot_i qdot - J_i qdd_{i-1})
//     N_i   = N_{i-1} (I - J_i|pre^+ J_i|pre) = N_{i-1} - J_i|pre^+ J_i|pre   (N_{i-1} J_i|pre^+ = J_i|pre^+)
//   q_des = q + dq_T (joint rows),  qd_des = qd_T,  qdd_des = qdd_T.
//
// (.)^+ is the truncated pseudo-inverse (singular values < singular_value_threshold dropped,
// PseudoInverse). e_i = x_i^des - x_i is the task error (for an orientation: the rotation vector of
// R_des R', world frame), xdd_i^cmd the desired task acceleration including any task-space feedback.
// dq_init is 0 to linearise around the current configuration, or [0_6; q_des_prev - q] to integrate
// from the previous target (directions no task commands then keep the previous target).
// Property: task i is achieved exactly (to first order) when it is compatible with the contact
// constraint and the tasks above it, and lower tasks never change J_k dq, J_k qd, J_k qdd of a higher
// task k (null-space projection).
#pragma once

#include <Eigen/Dense>
#include <span>
#include <string>
#include <vector>

#include "controllers/pseudo_inverse.h"

namespace phd::ctrl {

struct KinTask {
  std::string name;
  Eigen::MatrixXd J;          // [m x nv] task Jacobian
  Eigen::VectorXd Jdot_qdot;  // [m] task-space bias acceleration
  Eigen::VectorXd error;      // [m] x_des - x (m or rad)
  Eigen::VectorXd xd_des;     // [m] desired task velocity
  Eigen::VectorXd xdd_cmd;    // [m] desired task acceleration (feed-forward + task-space feedback)
};

struct KinWbcParams {
  double singular_value_threshold = 1e-4;  // absolute, in the Jacobians' units (m/rad, 1); >= 0
  void validate() const;                   // std::invalid_argument naming the field
};

struct KinWbcResult {
  Eigen::VectorXd delta_q;  // [nv] configuration change (base rows: rotation vector / translation)
  Eigen::VectorXd qd;       // [nv] desired generalised velocity
  Eigen::VectorXd qdd;      // [nv] desired generalised acceleration
  std::vector<int> task_rank;  // [T] rank of J_i|pre kept (0: the task is fully blocked above)
  int contact_rank = 0;        // rank of J_c kept
};

class KinWbc {
 public:
  explicit KinWbc(const KinWbcParams& params = {});
  // J_c [3k x nv] (k >= 0 rows allowed) with Jc_dot_qdot [3k]; qdot [nv]; delta_q_init [nv].
  // Throws std::invalid_argument on inconsistent sizes. Allocation-free after the first call with
  // the same sizes.
  void compute(const Eigen::MatrixXd& J_c, const Eigen::VectorXd& Jc_dot_qdot, const Eigen::VectorXd& qdot,
               std::span<const KinTask> tasks, const Eigen::VectorXd& delta_q_init, KinWbcResult& out);
  const KinWbcParams& params() const { return params_; }

 private:
  KinWbcParams params_;
  struct Level {             // workspace of one level (contact or task), kept between ticks
    PseudoInverse pinv;
    Eigen::MatrixXd Jpre, Jpinv;  // [m x nv] J N, [nv x m] (J N)^+
    Eigen::VectorXd r;            // [m]
    std::vector<int> sel;         // [m] columns of a selection task's unit rows
  };
  std::vector<Level> levels_;     // [1 + tasks]
  Eigen::MatrixXd N_;             // [nv x nv] null-space projector of the levels so far
  static bool selection_rows(const Eigen::MatrixXd& J, std::vector<int>& cols);
};

}  // namespace phd::ctrl
