// SPDX-License-Identifier: BSD-3-Clause
// One whole-body controller tick on a model built here: a 10 kg box standing on its four bottom corners,
// with a two-joint arm (two rotors of 0.05 kg m^2 that do not move the box). At rest, with references at
// the current state, the QP must carry the weight: the contact forces add up to m g upward.
#include <cmath>
#include <cstdio>

#include "controllers/whole_body_controller.h"

namespace {

using phd::ctrl::FloatingBaseState;

constexpr double kMass_kg = 10.0, kGravity_mps2 = 9.81;
constexpr int kJoints = 2;

Eigen::Matrix3d skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d s;
  s << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return s;
}

// qdot = [w_base; v_base; qd_joints] in the base frame, which is the world frame here (identity pose).
FloatingBaseState standing_box() {
  const int nv = 6 + kJoints;
  FloatingBaseState s;
  s.world_from_base.translation() = Eigen::Vector3d(0.0, 0.0, 0.2);  // box centre 0.2 m above the floor
  s.q_joints = Eigen::VectorXd::Zero(kJoints);
  s.qdot = Eigen::VectorXd::Zero(nv);
  s.M = Eigen::MatrixXd::Zero(nv, nv);
  s.M.topLeftCorner<3, 3>() = Eigen::Vector3d(0.1, 0.1, 0.1).asDiagonal();  // box inertia [kg m^2]
  s.M.block<3, 3>(3, 3) = kMass_kg * Eigen::Matrix3d::Identity();
  s.M.bottomRightCorner(kJoints, kJoints) = 0.05 * Eigen::MatrixXd::Identity(kJoints, kJoints);
  s.h = Eigen::VectorXd::Zero(nv);
  s.h[5] = kMass_kg * kGravity_mps2;  // gravity on the base's vertical velocity
  s.com_world_m = s.world_from_base.translation();
  s.J_com = Eigen::MatrixXd::Zero(3, nv);
  s.J_com.middleCols<3>(3).setIdentity();
  for (const double x : {-0.1, 0.1}) {
    for (const double y : {-0.1, 0.1}) {
      phd::ctrl::PointJacobian p;
      p.name = "corner";
      p.link = 0;
      const Eigen::Vector3d r(x, y, -0.2);  // from the box centre [m]
      p.position_world_m = s.com_world_m + r;
      p.J = Eigen::MatrixXd::Zero(3, nv);
      p.J.leftCols<3>() = -skew(r);  // v = v_base + w x r
      p.J.middleCols<3>(3).setIdentity();
      s.contacts.push_back(p);
    }
  }
  return s;
}

}  // namespace

int main() {
  const FloatingBaseState state = standing_box();
  phd::ctrl::WbcParams params = phd::ctrl::WbcParams::defaults(kJoints);
  params.torque_law = phd::ctrl::JointLawParams::uniform_phd(kJoints, {.k_Nm_per_rad = 100.0, .beta = 0.3});
  phd::ctrl::WholeBodyController wbc(params, kJoints);
  phd::ctrl::WbcReferences refs;
  refs.com_position_m = state.com_world_m;
  refs.posture_rad = state.q_joints;
  const phd::ctrl::WbcOutput& out = wbc.update(state, refs);

  double fz_N = 0.0;
  for (int c = 0; c < static_cast<int>(state.contacts.size()); ++c) fz_N += out.contact_forces_N[3 * c + 2];
  std::printf("whole-body controller: QP %s, contact forces carry %.3f N (m g = %.3f N), |tau| = %.3g N m\n",
              phd::ctrl::to_string(out.qp_status), fz_N, kMass_kg * kGravity_mps2, out.tau_act_Nm.norm());
  const bool ok = out.qp_status == phd::ctrl::QpStatus::Optimal && std::abs(fz_N - kMass_kg * kGravity_mps2) < 1e-3 * kMass_kg * kGravity_mps2 &&
                  out.tau_act_Nm.allFinite();
  return ok ? 0 : 1;
}
