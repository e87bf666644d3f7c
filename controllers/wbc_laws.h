// SPDX-License-Identifier: BSD-3-Clause
// Joint-space laws of the whole-body controller (paper Section IV), per joint j, with
//   dq_j = q_des_j - q_j [rad],  dqd_j = qd_des_j - qd_j [rad/s]  (q_des, qd_des from KinWBC).
//
// Acceleration level (DynWBC's target, eq. 20-21 and 23), units of acceleration:
//   PD,  eq. 21:  qdd_WBC_j = qdd_des_j + kp_j dq_j + kd_j dqd_j
//   PHD, eq. 23:  qdd_WBC_j = qdd_des_j + k_j dq_j + (k_j beta_j |dq_j| + n_j) dqd_j / (|dqd_j| + d_j)
//   Here PdParams/PhdParams are read in acceleration units: k [1/s^2], b [1/s], n [rad/s^2], d [rad/s].
//   Eq. 23 as printed has no feed-forward term; we keep eq. 21's qdd_des_j (KinWBC's acceleration,
//   zero for a constant set point) in both flavours so that PD and PHD differ only in the feedback.
//   The floating-base rows of qdd_WBC are KinWBC's qdd_des unchanged (no set point to feed back on).
//
// Torque level (eq. 25), units of torque:  tau_act = tau_WBC + tau_LL with
//   PD:    tau_LL_j = k_j dq_j + b_j dqd_j            (k [N m/rad], b [N m s/rad])
//   PHD:   tau_LL_j = phd_torque(phd_j, dq_j, dqd_j)  (eq. 10)
//   Mass-dependent damping (eq. 3-6): tau_LL = K dq + B dqd, K = diag(pd_j.k), B from
//          MassDependentDamping (model aware: uses M and J_c every tick; pd_j.b is unused).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "controllers/impedance.h"

namespace phd::ctrl {

enum class JointLawType { Pd, Phd, MassDependentDamping };
const char* to_string(JointLawType type);
// "pd", "phd", "mass_dependent_damping"; throws std::invalid_argument naming the accepted values.
JointLawType joint_law_type_from_string(const std::string& name);

struct JointLawParams {
  JointLawType type = JointLawType::Pd;
  std::vector<PdParams> pd;    // [n_joints] gains for Pd, and the stiffness K for MassDependentDamping
  std::vector<PhdParams> phd;  // [n_joints] gains for Phd
  double mdd_zeta = 0.7;       // damping ratio of eq. 6 (MassDependentDamping only), > 0

  // Throws std::invalid_argument "<where>.<field>: expected ..., got ..." (e.g. where = "torque_law").
  // The vector of the active type must have n_joints entries, each valid; acceleration_level rejects
  // MassDependentDamping (it is a torque-level law here).
  void validate(int n_joints, const std::string& where, bool acceleration_level) const;

  // Uniform gains on all n joints (convenience for tests and defaults).
  static JointLawParams uniform_pd(int n_joints, double k, double b);
  static JointLawParams uniform_phd(int n_joints, const PhdParams& phd);
};

// Spring and damping parts of the Pd or Phd law, per joint: out_spring_j + out_damping_j is the
// feedback. Sizes: dq, dqd [n]; outputs resized to n. type MassDependentDamping: spring = K dq and
// damping left at zero (the caller adds B dqd).
void joint_law_feedback(const JointLawParams& law, const Eigen::VectorXd& dq, const Eigen::VectorXd& dqd,
                        Eigen::VectorXd& out_spring, Eigen::VectorXd& out_damping);

}  // namespace phd::ctrl
