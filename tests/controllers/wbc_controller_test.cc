// SPDX-License-Identifier: BSD-3-Clause
// WholeBodyController: one tick over a random consistent model, checked against its parts by hand.
#include <gtest/gtest.h>

#include "random_matrices.h"

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "controllers/whole_body_controller.h"

namespace phd::ctrl {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

using test::gauss;

// Random standing-like model (see wbc_dyn_test.cc): h balanced by 80 N per point at qdd = 0.
FloatingBaseState random_state(std::mt19937_64& rng, int n, int k) {
  const int nv = 6 + n;
  FloatingBaseState s;
  s.q_joints = gauss(rng, n, 1);
  s.qdot = 0.3 * gauss(rng, nv, 1);
  const MatrixXd A = gauss(rng, nv, nv);
  s.M = A * A.transpose() / nv + MatrixXd::Identity(nv, nv);
  MatrixXd Jc(3 * k, nv);
  for (int c = 0; c < k; ++c) {
    PointJacobian p;
    p.name = "p";
    p.name += std::to_string(c);  // (not "p" + ...: GCC 12 -Wrestrict false positive)
    p.J = gauss(rng, 3, nv);
    p.Jdot_qdot = 0.1 * gauss(rng, 3, 1);
    Jc.middleRows(3 * c, 3) = p.J;
    s.contacts.push_back(p);
  }
  s.h = VectorXd::Zero(nv);
  for (int c = 0; c < k; ++c) s.h += Jc.middleRows(3 * c, 3).transpose() * Eigen::Vector3d(0, 0, 80.0);
  s.h += gauss(rng, nv, 1);
  s.J_com = gauss(rng, 3, nv);
  s.Jdot_qdot_com = 0.1 * gauss(rng, 3, 1);
  s.com_world_m = Eigen::Vector3d(0.0, 0.0, 0.68);
  s.com_velocity_mps = s.J_com * s.qdot;
  s.world_from_base.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  FrameJacobian torso;
  torso.name = "torso";
  torso.J = gauss(rng, 6, nv);
  torso.world_from_frame = s.world_from_base;
  s.frames.push_back(torso);
  return s;
}

WbcReferences refs_for(const FloatingBaseState& s) {
  WbcReferences r;
  r.com_position_m = s.com_world_m + Eigen::Vector3d(0.01, -0.02, 0.03);
  r.torso_orientation = Eigen::Quaterniond::Identity();
  r.posture_rad = s.q_joints + 0.05 * VectorXd::Ones(s.n_joints());
  return r;
}

// Hand computation of eq. 21/23 and 25 from the controller's own KinWBC outputs.
void expect_laws(const FloatingBaseState& s, const WbcParams& p, const WbcOutput& o) {
  const int n = s.n_joints();
  const VectorXd dq = o.q_des_rad - s.q_joints, dqd = o.qd_des_radps - s.qdot.tail(n);
  for (int j = 0; j < n; ++j) {
    double acc = 0.0;
    if (p.acceleration_law.type == JointLawType::Pd) {
      acc = p.acceleration_law.pd[j].k_Nm_per_rad * dq[j] + p.acceleration_law.pd[j].b_Nms_per_rad * dqd[j];
    } else {
      const PhdParams& h = p.acceleration_law.phd[j];
      acc = h.k_Nm_per_rad * dq[j] +
            (h.k_Nm_per_rad * h.beta * std::abs(dq[j]) + h.n_Nm) * dqd[j] / (std::abs(dqd[j]) + h.d_rad_s);
    }
    EXPECT_NEAR(o.qdd_wbc[6 + j], o.qdd_des[6 + j] + acc, 1e-10) << "joint " << j;
    double ll = 0.0;
    if (p.torque_law.type == JointLawType::Pd) {
      ll = p.torque_law.pd[j].k_Nm_per_rad * dq[j] + p.torque_law.pd[j].b_Nms_per_rad * dqd[j];
    } else if (p.torque_law.type == JointLawType::Phd) {
      const PhdParams& h = p.torque_law.phd[j];
      ll = h.k_Nm_per_rad * dq[j] +
           (h.k_Nm_per_rad * h.beta * std::abs(dq[j]) + h.n_Nm) * dqd[j] / (std::abs(dqd[j]) + h.d_rad_s);
    } else {
      ll = p.torque_law.pd[j].k_Nm_per_rad * dq[j] + o.damping_matrix.row(j).dot(dqd);
    }
    EXPECT_NEAR(o.tau_act_Nm[j], o.tau_wbc_Nm[j] + ll, 1e-9 * (1.0 + std::abs(o.tau_act_Nm[j]))) << "joint " << j;
  }
  EXPECT_EQ(o.qdd_wbc.head<6>(), o.qdd_des.head<6>());
}

TEST(WbcController, TickMatchesItsPartsPdAndPhd) {
  const int n = 10;
  for (int variant = 0; variant < 4; ++variant) {
    std::mt19937_64 rng(1 + variant);
    FloatingBaseState s = random_state(rng, n, 2);
    WbcParams p = WbcParams::defaults(n);
    p.torso_frame = "torso";
    if (variant & 1) p.acceleration_law = JointLawParams::uniform_phd(n, PhdParams{120.0, 0.3, 0.1, 0.05});
    if (variant & 2) p.torque_law = JointLawParams::uniform_phd(n, PhdParams{150.0, 0.4, 0.0, 0.01});
    WholeBodyController wbc(p, n);
    const WbcOutput& o = wbc.update(s, refs_for(s));
    ASSERT_EQ(o.qp_status, QpStatus::Optimal);
    EXPECT_FALSE(o.torque_held);
    ASSERT_EQ(o.tau_act_Nm.size(), n);
    EXPECT_EQ(o.contact_forces_N.size(), 6);
    EXPECT_EQ(o.task_rank, (std::vector<int>{3, 3, 4}));  // 16 - 6 contact rows - 3 - 3 = 4 for the posture
    expect_laws(s, p, o);
    // The centre-of-mass task is met to first order by the joint targets (KinWBC's own guarantee).
    EXPECT_GT((o.q_des_rad - s.q_joints).norm(), 1e-3);
  }
}

// Line feet: toe and heel of one rigid link. The controller reduces each pair's 6 rows to 5 (the sixth
// is identically zero); every output must equal the unreduced computation, forced here by giving the
// points of each pair different link ids.
TEST(WbcController, LineFootContactPairsGiveTheSameTick) {
  const int n = 10, nv = 16;
  std::mt19937_64 rng(21);
  FloatingBaseState s = random_state(rng, n, 4);
  for (int foot = 0; foot < 2; ++foot) {
    const MatrixXd Jb = gauss(rng, 6, nv);  // the foot's twist [w; v] at its origin
    const Eigen::Vector3d origin(0.0, foot == 0 ? 0.1 : -0.1, 0.07);
    for (int pt = 0; pt < 2; ++pt) {
      PointJacobian& c = s.contacts[2 * foot + pt];
      const Eigen::Vector3d r = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()) *
                                Eigen::Vector3d(pt == 0 ? 0.10 : -0.06, 0.0, -0.07);
      Eigen::Matrix3d rx;
      rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
      c.link = 3 + 4 * foot;
      c.position_world_m = origin + r;
      c.J = Jb.bottomRows(3) - rx * Jb.topRows(3);  // v + w x r
    }
  }
  for (int variant = 0; variant < 3; ++variant) {
    WbcParams p = WbcParams::defaults(n);
    p.torso_frame = "torso";
    p.contact_consistent_base_feedback = variant != 1;
    if (variant == 1) p.acceleration_law = JointLawParams::uniform_phd(n, PhdParams{120.0, 0.3, 0.1, 0.05});
    if (variant == 2) p.torque_law.type = JointLawType::MassDependentDamping;
    FloatingBaseState unpaired = s;
    for (int c = 0; c < 4; ++c) unpaired.contacts[c].link = 100 + c;
    WholeBodyController paired_wbc(p, n), unpaired_wbc(p, n);
    const WbcOutput a = paired_wbc.update(s, refs_for(s));
    const WbcOutput b = unpaired_wbc.update(unpaired, refs_for(unpaired));
    ASSERT_EQ(a.qp_status, QpStatus::Optimal) << variant;
    ASSERT_EQ(b.qp_status, QpStatus::Optimal) << variant;
    EXPECT_EQ(a.task_rank, b.task_rank) << variant;
    EXPECT_LT((a.q_des_rad - b.q_des_rad).norm(), 1e-9) << variant;
    EXPECT_LT((a.qdd_des - b.qdd_des).norm(), 1e-8 * (1.0 + b.qdd_des.norm())) << variant;
    EXPECT_LT((a.qdd_wbc - b.qdd_wbc).norm(), 1e-8 * (1.0 + b.qdd_wbc.norm())) << variant;
    EXPECT_LT((a.tau_act_Nm - b.tau_act_Nm).norm(), 1e-7 * (1.0 + b.tau_act_Nm.norm())) << variant;
    if (variant == 2) {
      EXPECT_LT((a.damping_matrix - b.damping_matrix).norm(), 1e-8 * b.damping_matrix.norm());
    }
  }
}

// Contact-consistent base feedback: the base rows of qdd_WBC gain the least-squares base acceleration
// a_b of J_c,base a_b = -J_c,joints fb (fb the joint feedback). Both feet (12 rows, full column rank:
// the normal equations) and one point (3 rows, rank 3: the pivoted QR's basic solution) against
// Eigen's pivoted QR solve.
TEST(WbcController, BaseFeedbackIsTheLeastSquaresBaseAcceleration) {
  const int n = 10;
  for (int k : {4, 1}) {
    std::mt19937_64 rng(40 + k);
    FloatingBaseState s = random_state(rng, n, k);
    WbcParams p = WbcParams::defaults(n);
    p.torso_frame = "torso";
    p.contact_consistent_base_feedback = true;
    WholeBodyController wbc(p, n);
    const WbcOutput& o = wbc.update(s, refs_for(s));
    MatrixXd Jc(3 * k, 16);
    for (int c = 0; c < k; ++c) Jc.middleRows(3 * c, 3) = s.contacts[c].J;
    const VectorXd fb = o.qdd_wbc.tail(n) - o.qdd_des.tail(n);
    const VectorXd rhs = -Jc.rightCols(n) * fb;
    const VectorXd expected = Jc.leftCols(6).colPivHouseholderQr().solve(rhs);
    const VectorXd got = o.qdd_wbc.head(6) - o.qdd_des.head(6);
    EXPECT_LT((got - expected).norm(), 1e-9 * (1.0 + expected.norm())) << k << " contact points";
    if (k == 4) {
      EXPECT_GT(expected.norm(), 1e-6);  // a real correction, not a trivial zero
    }
  }
}

#if defined(__GLIBC__)
}  // namespace
}  // namespace phd::ctrl
long phd_test_allocation_count();  // qp_solver_test.cc: malloc-family calls so far (glibc)
namespace phd::ctrl {
namespace {

// The control loop allocates nothing once the controller has seen its sizes: line feet (contact pairs
// reduced), base feedback, PD and PHD at both levels, over ticks with changing states.
TEST(WbcController, TickAllocatesNothingAfterTheFirst) {
  const int n = 10, nv = 16;
  std::mt19937_64 rng(33);
  FloatingBaseState s = random_state(rng, n, 4);
  for (int c = 0; c < 4; ++c) {
    s.contacts[c].link = 3 + 4 * (c / 2);
    s.contacts[c].position_world_m = Eigen::Vector3d(c % 2 ? -0.05 : 0.08, c < 2 ? 0.1 : -0.1, 0.0);
  }
  for (int foot = 0; foot < 2; ++foot) {  // rigid feet: the pair's J differ by w x (r_a - r_b)
    const MatrixXd Jw = gauss(rng, 3, nv);
    const Eigen::Vector3d d = s.contacts[2 * foot].position_world_m - s.contacts[2 * foot + 1].position_world_m;
    Eigen::Matrix3d dx;
    dx << 0, -d.z(), d.y(), d.z(), 0, -d.x(), -d.y(), d.x(), 0;
    s.contacts[2 * foot].J = s.contacts[2 * foot + 1].J - dx * Jw;
  }
  for (int variant = 0; variant < 3; ++variant) {  // PD/PD, PHD/PHD, PD + mass-dependent damping
    WbcParams p = WbcParams::defaults(n);
    p.torso_frame = "torso";
    p.contact_consistent_base_feedback = true;  // as the shipped DRACO experiments run
    if (variant == 1) {
      p.acceleration_law = JointLawParams::uniform_phd(n, PhdParams{120.0, 0.3, 0.1, 0.05});
      p.torque_law = JointLawParams::uniform_phd(n, PhdParams{150.0, 0.4, 0.0, 0.01});
    }
    if (variant == 2) {
      p.torque_law.type = JointLawType::MassDependentDamping;
      p.torque_law.mdd_zeta = 0.5;
    }
    WholeBodyController wbc(p, n);
    const WbcReferences refs = refs_for(s);
    FloatingBaseState st = s;
    ASSERT_EQ(wbc.update(st, refs).qp_status, QpStatus::Optimal);
    std::vector<VectorXd> qdots;  // prepared before counting
    for (int t = 0; t < 20; ++t) qdots.push_back(s.qdot + 0.01 * t * VectorXd::Ones(nv));
    const long before = phd_test_allocation_count();
    for (int t = 0; t < 20; ++t) {
      st.qdot = qdots[t];
      const WbcOutput& o = wbc.update(st, refs);
      EXPECT_EQ(o.qp_status, QpStatus::Optimal);
      EXPECT_FALSE(o.damping_failed);
    }
    EXPECT_EQ(phd_test_allocation_count() - before, 0) << "variant " << variant;
  }
}
#endif

TEST(WbcController, MassDependentDampingAtTheLowLevel) {
  const int n = 10;
  std::mt19937_64 rng(9);
  FloatingBaseState s = random_state(rng, n, 1);
  WbcParams p = WbcParams::defaults(n);
  p.torque_law = JointLawParams::uniform_pd(n, 100.0, 0.0);
  p.torque_law.type = JointLawType::MassDependentDamping;
  p.torque_law.mdd_zeta = 0.5;
  WholeBodyController wbc(p, n);
  const WbcOutput& o = wbc.update(s, refs_for(s));
  ASSERT_FALSE(o.damping_failed);
  // Same B from the class directly, J_e = [0 I].
  MatrixXd Je = MatrixXd::Zero(n, 16);
  Je.rightCols(n).setIdentity();
  MassDependentDampingParams mp;
  mp.zeta = 0.5;
  MassDependentDamping mdd(mp);
  MatrixXd B;
  ASSERT_TRUE(mdd.compute(s.M, s.contacts[0].J, Je, 100.0 * MatrixXd::Identity(n, n), B));
  EXPECT_LT((o.damping_matrix - B).norm(), 1e-12 * B.norm());
  expect_laws(s, p, o);
}

TEST(WbcController, BaseOrientationTaskUsesTheRotationVector) {
  const int n = 4;
  std::mt19937_64 rng(4);
  FloatingBaseState s = random_state(rng, n, 0);
  s.world_from_base.linear().setIdentity();
  s.qdot.setZero();
  WbcParams p = WbcParams::defaults(n);
  p.com_task = false;
  p.posture_task = false;
  p.torso_gains.kp_per_s2 = 1.0;  // xdd_cmd = e
  WholeBodyController wbc(p, n);
  WbcReferences r;
  r.torso_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const WbcOutput& o = wbc.update(s, r);
  EXPECT_LT((o.qdd_des.head<3>() - Eigen::Vector3d(0, 0, 0.3)).norm(), 1e-12);
  EXPECT_LT(o.qdd_des.tail(n + 3).norm(), 1e-12);
}

TEST(WbcController, FailedSolveHoldsTorqueAndBadWiringThrows) {
  const int n = 10;
  std::mt19937_64 rng(5);
  FloatingBaseState s = random_state(rng, n, 2);
  WbcParams p = WbcParams::defaults(n);
  p.torso_frame = "torso";
  WholeBodyController wbc(p, n);
  const WbcReferences r = refs_for(s);
  const VectorXd tau_wbc = wbc.update(s, r).tau_wbc_Nm;
  FloatingBaseState broken = s;
  broken.M(7, 7) = std::nan("");
  const WbcOutput& o = wbc.update(broken, r);
  EXPECT_TRUE(o.torque_held);
  EXPECT_NE(o.qp_status, QpStatus::Optimal);
  EXPECT_EQ(o.qp_failures_total, 1);
  EXPECT_EQ(o.tau_wbc_Nm, tau_wbc);

  FloatingBaseState no_torso = s;
  no_torso.frames.clear();
  EXPECT_THROW(wbc.update(no_torso, r), std::invalid_argument);
  WbcReferences short_posture = r;
  short_posture.posture_rad = VectorXd::Zero(3);
  EXPECT_THROW(wbc.update(s, short_posture), std::invalid_argument);
  WholeBodyController other(WbcParams::defaults(9), 9);
  EXPECT_THROW(other.update(s, r), std::invalid_argument);
}

TEST(WbcController, ValidateNamesTheField) {
  const int n = 10;
  auto message = [&](const WbcParams& p) {
    try {
      p.validate(n);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  WbcParams p = WbcParams::defaults(n);
  EXPECT_EQ(message(p), "");
  p.dyn.qdd_weight = 0.0;
  EXPECT_EQ(message(p).rfind("dyn.qdd_weight:", 0), 0u) << message(p);
  p = WbcParams::defaults(n);
  p.acceleration_law.type = JointLawType::MassDependentDamping;
  EXPECT_EQ(message(p).rfind("acceleration_law.type", 0), 0u) << message(p);
  p = WbcParams::defaults(n);
  p.torque_law.pd.resize(3);
  EXPECT_EQ(message(p).rfind("torque_law.pd", 0), 0u) << message(p);
  p = WbcParams::defaults(n);
  p.com_gains.kd_per_s = -1.0;
  EXPECT_EQ(message(p).rfind("com_gains.kd_per_s", 0), 0u) << message(p);
  p = WbcParams::defaults(n);
  p.dyn.normal_force_weight = -1.0;
  EXPECT_THROW(WholeBodyController(p, n), std::invalid_argument);
}

TEST(WbcController, FromPreviousKeepsTheTargetWhereNoTaskActs) {
  const int n = 10;
  std::mt19937_64 rng(8);
  FloatingBaseState s = random_state(rng, n, 2);
  s.world_from_base.setIdentity();
  WbcParams p = WbcParams::defaults(n);
  p.torso_frame = "torso";
  p.posture_task = false;  // 16 - 6 - 3 - 3 = 4 directions no task commands
  p.q_des_integration = QdesIntegration::FromPrevious;
  WholeBodyController wbc(p, n);
  p.q_des_integration = QdesIntegration::FromCurrent;
  WholeBodyController current(p, n);
  const WbcReferences r = refs_for(s);
  const VectorXd q_des_1 = wbc.update(s, r).q_des_rad;
  EXPECT_LT((current.update(s, r).q_des_rad - q_des_1).norm(), 1e-12);  // same on the first tick
  EXPECT_LT((wbc.update(s, r).q_des_rad - q_des_1).norm(), 1e-9);      // same state: same target

  // Move the robot along a direction that no task sees and that does not rotate the base (the model's
  // Jacobians are kept: the tasks' errors do not change to first order).
  MatrixXd C(15, 16);
  C << s.contacts[0].J, s.contacts[1].J, s.J_com, s.frames[0].J.topRows(3), MatrixXd::Identity(3, 16);
  Eigen::FullPivLU<MatrixXd> lu(C);
  ASSERT_EQ(lu.dimensionOfKernel(), 1);
  const VectorXd v = 0.05 * lu.kernel().col(0).normalized();
  FloatingBaseState moved = s;
  moved.q_joints += v.tail(n);
  moved.world_from_base.translation() += v.segment<3>(3);
  wbc.update(s, r);
  current.update(s, r);
  const VectorXd q_prev = wbc.update(moved, r).q_des_rad;
  const VectorXd q_curr = current.update(moved, r).q_des_rad;
  EXPECT_LT((q_prev - q_des_1).norm(), 1e-9);                          // target kept
  EXPECT_LT((q_curr - (q_des_1 + v.tail(n))).norm(), 1e-9);            // target follows the robot
  EXPECT_GT(v.tail(n).norm(), 1e-3);
  wbc.reset();
  EXPECT_LT((wbc.update(moved, r).q_des_rad - q_curr).norm(), 1e-12);  // reset forgets the target
}

}  // namespace
}  // namespace phd::ctrl
