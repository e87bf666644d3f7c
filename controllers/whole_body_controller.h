// SPDX-License-Identifier: BSD-3-Clause
// Whole-body controller of the paper's DRACO experiments (Section IV, Fig. 3): one tick maps
// (parameters, controller state, FloatingBaseState, references) to joint torques.
//
//  1. Tasks (world frame), in priority order after the contact constraint (KinWBC, kin_wbc.h):
//       centre of mass   e = p_com^des - p_com,           J = J_com,        3 rows
//       torso orientation e = log(R_des R') (rot. vector), J = angular rows of the torso frame (or
//                          of the floating base, [R 0 0], when torso_frame is empty), 3 rows
//       joint posture    e = q_post^des - q,              J = [0 I],        n rows
//     each with xdd_cmd = xdd_ref + kp e + kd (xd_ref - J qdot) (task gains default 0: the feedback
//     is in the joint-space law of step 2, as in eq. 21). -> q_des, qd_des (joints), qdd_des (nv).
//  2. qdd_WBC = [qdd_des_base ; qdd_des_j + law(q_des - q, qd_des - qd)], law = PD (eq. 21) or PHD
//     (eq. 23) in acceleration units (wbc_laws.h).
//  3. DynWBC QP (eq. 15-22, dyn_wbc.h) -> tau_WBC, contact forces (held on a failed solve).
//  4. tau_act = tau_WBC + tau_LL (eq. 25), tau_LL = PD, PHD (eq. 10) or K dq + B dqd with B the
//     mass-dependent damping of eq. 3-6 in joint space (J_e = [0 I], mass_dependent_damping.h);
//     optionally clipped to +-output_torque_limit_Nm.
// Every contact point of the state is treated as an active contact (double support).
// Contact rows: two points on one rigid link (a line foot's toe and heel, a and b) give 6 rows of rank 5,
// since e'(v_a - v_b) = 0 for e along the line. Their rows are rotated orthogonally into (v_a + v_b)/sqrt2
// and the two components of (v_a - v_b)/sqrt2 across the line, and the identically zero row is dropped.
// Row space, least-squares solutions and pseudo-inverses are those of the 6 rows (an orthogonal map of
// the rows, less a zero row); the constraint is then full rank, so the pseudo-inverses of KinWBC and the
// mass-dependent damping skip their eigensolver. DynWBC still sees every point's force.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

#include "controllers/dyn_wbc.h"
#include "controllers/floating_base_state.h"
#include "controllers/kin_wbc.h"
#include "controllers/mass_dependent_damping.h"
#include "controllers/wbc_laws.h"

namespace phd::ctrl {

struct TaskGains {
  double kp_per_s2 = 0.0;  // task-space stiffness of xdd_cmd, >= 0
  double kd_per_s = 0.0;   // task-space damping, >= 0
  void validate(const std::string& where) const;
};

enum class QdesIntegration {
  FromCurrent,   // q_des = q + dq (linearised at the measured configuration, WBLC default)
  FromPrevious,  // dq starts from the previous targets seen from the current state ([base target
                 // displacement in the base frame; q_des_prev - q]), so directions no task commands
                 // keep the previous target instead of following the measured q
};

struct WbcParams {
  KinWbcParams kin;
  bool com_task = true;
  bool torso_task = true;
  bool posture_task = true;
  std::string torso_frame;  // name in FloatingBaseState::frames; empty: the floating base itself
  TaskGains com_gains, torso_gains, posture_gains;
  QdesIntegration q_des_integration = QdesIntegration::FromCurrent;
  // Give the floating-base rows of qdd_WBC the base acceleration that keeps the contact points still
  // under the joint feedback (least squares: J_c,base a_b = -J_c,joints (spring + damping)), so that the
  // QP does not have to relax the joint feedback against the contact-acceleration cost. Off: the base
  // rows are KinWBC's qdd_des unchanged (the default).
  bool contact_consistent_base_feedback = false;
  DynWbcParams dyn;
  JointLawParams acceleration_law;  // eq. 21 (pd) or 23 (phd), acceleration units
  JointLawParams torque_law;        // eq. 25: pd, phd or mass_dependent_damping, torque units
  MassDependentDampingParams mdd;   // used when torque_law.type == MassDependentDamping (zeta from
                                    // torque_law.mdd_zeta)
  double output_torque_limit_Nm = std::numeric_limits<double>::infinity();  // |tau_act| clip, > 0
  // Throws std::invalid_argument "<field>: expected ..., got ..." (e.g. "dyn.qdd_weight: ...").
  void validate(int n_joints) const;
  // DRACO-like defaults for n joints: acceleration PD kp 100 1/s^2, kd 20 1/s; low-level PD k 100 N m/rad,
  // b 10 N m s/rad.
  static WbcParams defaults(int n_joints);
};

struct WbcReferences {
  Eigen::Vector3d com_position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_acceleration_mps2 = Eigen::Vector3d::Zero();
  Eigen::Quaterniond torso_orientation = Eigen::Quaterniond::Identity();  // world_from_torso
  Eigen::Vector3d torso_angular_velocity_radps = Eigen::Vector3d::Zero();  // world frame
  Eigen::Vector3d torso_angular_acceleration_radps2 = Eigen::Vector3d::Zero();
  Eigen::VectorXd posture_rad;             // [n] (required when posture_task)
  Eigen::VectorXd posture_velocity_radps;  // [n] or empty (= 0)
  Eigen::VectorXd posture_acceleration_radps2;  // [n] or empty (= 0)
};

struct WbcOutput {
  Eigen::VectorXd tau_act_Nm;        // [n] the torque to apply
  Eigen::VectorXd tau_wbc_Nm;        // [n] DynWBC's (held on a failed solve)
  Eigen::VectorXd tau_ll_spring_Nm;  // [n] low-level spring part (k dq, or K dq)
  Eigen::VectorXd tau_ll_damping_Nm; // [n] low-level damping part (b dqd, PHD term, or B dqd)
  Eigen::VectorXd q_des_rad;         // [n] KinWBC targets
  Eigen::VectorXd qd_des_radps;      // [n]
  Eigen::VectorXd qdd_des;           // [nv] KinWBC acceleration
  Eigen::VectorXd qdd_wbc;           // [nv] eq. 21/23 target given to the QP
  Eigen::VectorXd contact_forces_N;  // [3k] (held on a failed solve)
  Eigen::MatrixXd damping_matrix;    // [n x n] B of eq. 6 (MassDependentDamping only)
  QpStatus qp_status = QpStatus::InvalidInput;
  bool torque_held = false;          // DynWBC failed this tick; tau_wbc is the last good one
  bool damping_failed = false;       // B could not be computed (last B kept)
  long qp_failures_total = 0;
  int qp_iterations = 0;
  double qp_objective = 0.0;
  double qp_solve_time_s = 0.0;      // wall-clock diagnostics, never data
  std::vector<int> task_rank;        // kept rank of each active task (com, torso, posture order)
};

class WholeBodyController {
 public:
  // Validates params (std::invalid_argument naming the field).
  WholeBodyController(const WbcParams& params, int n_joints);
  // One control tick. Throws std::invalid_argument for sizes that do not match n_joints, or a
  // missing torso frame; never for a failed QP (reported in the output, torque held).
  const WbcOutput& update(const FloatingBaseState& state, const WbcReferences& refs);
  const WbcOutput& output() const { return out_; }
  const WbcParams& params() const { return params_; }
  void reset();  // forget q_des_prev, the held torque and the counters

 private:
  WbcParams params_;
  int n_;
  KinWbc kin_;
  DynWbc dyn_;
  MassDependentDamping mdd_;
  std::vector<KinTask> tasks_;
  KinWbcResult kin_out_;
  WbcOutput out_;
  Eigen::MatrixXd Jc_, Je_, K_;  // Jc_: [rows x nv] contact rows (point pairs reduced), Je_ = [0 I], K_ low-level stiffness
  std::vector<int> pair_of_;     // [k] the other point of a contact on the same link, or -1
  Eigen::VectorXd Jc_dot_qdot_, dq0_, dq_, dqd_, spring_, damping_, fb_, rhs_;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> base_qr_;
  Eigen::MatrixXd Jdiff_;                       // [3 x nv] J_a - J_b of a contact pair
  Eigen::RowVectorXd row_;                      // [nv] e' (J_a - J_b)
  Eigen::VectorXd base_x_, base_y_;             // [6] base feedback acceleration, work
  Eigen::MatrixXd base_gram_, base_l_;          // [6 x 6] J_b'J_b, its inverse Cholesky factor
  bool base_normal_equations();                 // base_x_ from rhs_: normal equations, if well posed
  void base_pivoted_qr();                       // ... else the pivoted QR
  Eigen::Isometry3d base_target_ = Eigen::Isometry3d::Identity();  // world_from_base target (FromPrevious)
  bool have_prev_ = false;
};

}  // namespace phd::ctrl
