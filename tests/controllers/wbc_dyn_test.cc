// SPDX-License-Identifier: BSD-3-Clause
// DynWBC (QP of eq. 15-22) on random but consistent floating-base "models": M SPD, h, J_c.
#include <gtest/gtest.h>

#include "random_matrices.h"

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "controllers/dyn_wbc.h"

namespace phd::ctrl {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

using test::gauss;

// A random model of n joints and k contact points whose bias h is balanced by the contact forces
// F0 at qdd = 0 (h = J_c' F0 + noise): standing-like, so the optimum has forces near F0.
FloatingBaseState random_state(std::mt19937_64& rng, int n, int k, const Eigen::Vector3d& F0, double noise = 1.0) {
  const int nv = 6 + n;
  FloatingBaseState s;
  s.q_joints = gauss(rng, n, 1);
  s.qdot = gauss(rng, nv, 1);
  const MatrixXd A = gauss(rng, nv, nv);
  s.M = A * A.transpose() / nv + MatrixXd::Identity(nv, nv);
  MatrixXd Jc(3 * k, nv);
  VectorXd Fs(3 * k);
  for (int c = 0; c < k; ++c) {
    PointJacobian p;
    p.name = "p";
    p.name += std::to_string(c);  // (not "p" + ...: GCC 12 -Wrestrict false positive)
    p.J = gauss(rng, 3, nv);
    p.Jdot_qdot = 0.1 * gauss(rng, 3, 1);
    Jc.middleRows(3 * c, 3) = p.J;
    Fs.segment<3>(3 * c) = F0;
    s.contacts.push_back(p);
  }
  s.h = Jc.transpose() * Fs + noise * gauss(rng, nv, 1);
  return s;
}

MatrixXd stacked_Jc(const FloatingBaseState& s) {
  MatrixXd Jc(3 * s.contacts.size(), s.nv());
  for (std::size_t c = 0; c < s.contacts.size(); ++c) Jc.middleRows(3 * c, 3) = s.contacts[c].J;
  return Jc;
}

// The equality-constrained optimum in closed form: min x'Wx s.t. A x = b -> x = W^-1 A'(A W^-1 A')^-1 b.
VectorXd closed_form(const QpProblem& qp) {
  const VectorXd Winv = (0.5 * qp.H.diagonal()).cwiseInverse();
  const MatrixXd AWinv = qp.A_eq * Winv.asDiagonal();
  const MatrixXd S = AWinv * qp.A_eq.transpose();
  return AWinv.transpose() * S.ldlt().solve(qp.b_eq);
}

// Checks the physics identities of a solution, independently of the QP's matrices.
void expect_consistent(const FloatingBaseState& s, const VectorXd& qdd_wbc, const DynWbcResult& r, double tol) {
  const int nv = s.nv(), n = s.n_joints();
  const MatrixXd Jc = stacked_Jc(s);
  VectorXd Jdq(Jc.rows());
  for (std::size_t c = 0; c < s.contacts.size(); ++c) Jdq.segment<3>(3 * c) = s.contacts[c].Jdot_qdot;
  EXPECT_LT((r.qdd - qdd_wbc - r.delta_qdd).norm(), tol);                                   // eq. 20
  EXPECT_LT((r.contact_accelerations_mps2 - Jc * r.qdd - Jdq).norm(), tol);                 // eq. 18
  const VectorXd gen = s.M * r.qdd + s.h - Jc.transpose() * r.contact_forces_N;
  EXPECT_LT(gen.head<6>().norm(), tol * (1.0 + s.h.norm()));                                // eq. 19, base rows
  EXPECT_LT((gen.tail(n) - r.tau_wbc_Nm).norm(), tol * (1.0 + s.h.norm()));                 // eq. 19, joints
  EXPECT_EQ(r.tau_wbc_Nm.size(), n);
  EXPECT_EQ(r.qdd.size(), nv);
}

TEST(WbcDyn, NoActiveInequalityMatchesClosedFormInverseDynamics) {
  int checked = 0;
  for (int seed = 0; seed < 40 && checked < 10; ++seed) {
    std::mt19937_64 rng(seed);
    FloatingBaseState s = random_state(rng, 10, 4, {5.0, -3.0, 80.0});
    const VectorXd qdd_wbc = gauss(rng, s.nv(), 1);
    DynWbc dyn;
    const DynWbcResult& r = dyn.solve(s, qdd_wbc);
    const VectorXd xs = closed_form(dyn.problem());
    const VectorXd slack = dyn.problem().A_in * xs - dyn.problem().b_in;
    if (slack.minCoeff() < 1e-3) continue;  // an inequality would be active: not this test's case
    ++checked;
    ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
    EXPECT_EQ(r.active_constraints, 0);
    const int nv = s.nv();
    EXPECT_LT((r.delta_qdd - xs.head(nv)).norm(), 1e-8 * (1.0 + xs.norm()));
    EXPECT_LT((r.contact_forces_N - xs.segment(nv, 12)).norm(), 1e-8 * (1.0 + xs.norm()));
    // tau = S (M qdd + h - J_c' F) from the closed-form optimum.
    const VectorXd qdd = qdd_wbc + xs.head(nv);
    const VectorXd tau = (s.M * qdd + s.h - stacked_Jc(s).transpose() * xs.segment(nv, 12)).tail(10);
    EXPECT_LT((r.tau_wbc_Nm - tau).norm(), 1e-8 * (1.0 + tau.norm()));
    // Objective of eq. 15.
    const VectorXd F = xs.segment(nv, 12), a = xs.tail(12), d = xs.head(nv);
    double obj = 100.0 * d.squaredNorm() + 1000.0 * a.squaredNorm();
    for (int c = 0; c < 4; ++c)
      obj += 1.0 * (F[3 * c] * F[3 * c] + F[3 * c + 1] * F[3 * c + 1]) + 0.01 * F[3 * c + 2] * F[3 * c + 2];
    EXPECT_NEAR(r.objective, obj, 1e-8 * obj);
    expect_consistent(s, qdd_wbc, r, 1e-8);
  }
  EXPECT_GE(checked, 5) << "too few random problems with no active inequality";
}

TEST(WbcDyn, FrictionPyramidRespectedWhenActive) {
  for (int seed = 0; seed < 10; ++seed) {
    std::mt19937_64 rng(50 + seed);
    FloatingBaseState s = random_state(rng, 10, 4, {60.0, -45.0, 80.0});  // far outside mu = 0.3
    const VectorXd qdd_wbc = gauss(rng, s.nv(), 1);
    DynWbcParams p;
    p.friction_coefficient = 0.3;
    DynWbc dyn(p);
    const DynWbcResult& r = dyn.solve(s, qdd_wbc);
    ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
    const VectorXd xs = closed_form(dyn.problem());
    const VectorXd slack = dyn.problem().A_in * xs - dyn.problem().b_in;
    ASSERT_LT(slack.head(24).minCoeff(), -1.0) << "the unconstrained optimum should violate the pyramid";
    EXPECT_GT(r.active_constraints, 0);
    EXPECT_GT(r.objective, 0.0);
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d f = r.contact_forces_N.segment<3>(3 * c);
      EXPECT_GE(f.z(), -1e-9);
      EXPECT_LE(f.z(), 500.0 + 1e-9);
      EXPECT_LE(std::abs(f.x()), 0.3 * f.z() + 1e-8) << "contact " << c;
      EXPECT_LE(std::abs(f.y()), 0.3 * f.z() + 1e-8) << "contact " << c;
    }
    expect_consistent(s, qdd_wbc, r, 1e-8);
  }
}

TEST(WbcDyn, NormalForceAndTorqueBoundsRespectedWhenActive) {
  std::mt19937_64 rng(77);
  FloatingBaseState s = random_state(rng, 10, 4, {0.0, 0.0, 2000.0}, 30.0);
  const VectorXd qdd_wbc = gauss(rng, s.nv(), 1);
  DynWbcParams p;
  p.torque_min_Nm = -20.0;
  p.torque_max_Nm = 15.0;
  p.normal_force_max_N = 500.0;
  DynWbc dyn(p);
  const DynWbcResult& r = dyn.solve(s, qdd_wbc);
  ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
  bool some_bound_active = false;
  for (int c = 0; c < 4; ++c) {
    const double fz = r.contact_forces_N[3 * c + 2];
    EXPECT_GE(fz, -1e-9);
    EXPECT_LE(fz, 500.0 + 1e-8);
    some_bound_active |= fz > 500.0 - 1e-6;
  }
  for (int j = 0; j < 10; ++j) {
    EXPECT_GE(r.tau_wbc_Nm[j], -20.0 - 1e-8);
    EXPECT_LE(r.tau_wbc_Nm[j], 15.0 + 1e-8);
    some_bound_active |= r.tau_wbc_Nm[j] > 15.0 - 1e-6 || r.tau_wbc_Nm[j] < -20.0 + 1e-6;
  }
  EXPECT_TRUE(some_bound_active);
  expect_consistent(s, qdd_wbc, r, 1e-8);
}

TEST(WbcDyn, InfeasibleIsFlaggedAndLastTorqueHeld) {
  // Rigid contacts (xdd_c = 0) and torques within +-1 N m: with h = J_c' F0 (F0 inside the cone) the
  // robot stands with tau = 0; with h = -J_c' F0 it would need pulling contacts: infeasible.
  std::mt19937_64 rng(11);
  FloatingBaseState good = random_state(rng, 10, 2, {2.0, 1.0, 80.0}, 0.0);
  for (auto& c : good.contacts) c.Jdot_qdot.setZero();
  FloatingBaseState bad = good;
  bad.h = -good.h;
  DynWbcParams p;
  p.rigid_contacts = true;
  p.torque_min_Nm = -1.0;
  p.torque_max_Nm = 1.0;
  DynWbc dyn(p);
  const VectorXd zero = VectorXd::Zero(good.nv());

  // First tick failing: zero torque held, flagged.
  DynWbcResult r = dyn.solve(bad, zero);
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  EXPECT_TRUE(r.held);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.failures_total, 1);
  EXPECT_TRUE(r.tau_wbc_Nm.isZero());

  r = dyn.solve(good, zero);
  ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
  EXPECT_FALSE(r.held);
  EXPECT_EQ(r.failures_consecutive, 0);
  EXPECT_LT(r.contact_accelerations_mps2.norm(), 1e-9);
  const VectorXd tau_good = r.tau_wbc_Nm, F_good = r.contact_forces_N;

  r = dyn.solve(bad, zero);
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  EXPECT_TRUE(r.held);
  EXPECT_EQ(r.tau_wbc_Nm, tau_good);
  EXPECT_EQ(r.contact_forces_N, F_good);
  EXPECT_EQ(r.failures_total, 2);
  EXPECT_EQ(r.failures_consecutive, 1);

  // Non-finite model numbers: InvalidInput, held, no throw.
  FloatingBaseState nan_state = good;
  nan_state.h[3] = std::nan("");
  r = dyn.solve(nan_state, zero);
  EXPECT_EQ(r.status, QpStatus::InvalidInput);
  EXPECT_TRUE(r.held);
  EXPECT_EQ(r.tau_wbc_Nm, tau_good);
  EXPECT_EQ(r.failures_consecutive, 2);
  EXPECT_EQ(r.failures_total, 3);

  // The soft (paper) formulation of the same problem is feasible: F = 0, tau = 0 is always possible.
  DynWbcParams soft = p;
  soft.rigid_contacts = false;
  DynWbc dyn_soft(soft);
  EXPECT_EQ(dyn_soft.solve(bad, zero).status, QpStatus::Optimal);
}

TEST(WbcDyn, ValidateRejectsNonConvexWeightsAndBadBounds) {
  auto message = [](DynWbcParams p) {
    try {
      p.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  DynWbcParams p;
  EXPECT_EQ(message(p), "");
  p.qdd_weight = 0.0;
  EXPECT_NE(message(p).find("qdd_weight"), std::string::npos);
  EXPECT_NE(message(p).find("non-convex"), std::string::npos);
  p = {};
  p.normal_force_weight = -0.01;
  EXPECT_NE(message(p).find("normal_force_weight"), std::string::npos);
  p = {};
  p.contact_acceleration_weight = std::nan("");
  EXPECT_NE(message(p).find("contact_acceleration_weight"), std::string::npos);
  p = {};
  p.tangential_force_weight = 0.0;
  EXPECT_NE(message(p).find("tangential_force_weight"), std::string::npos);
  p = {};
  p.friction_coefficient = 0.0;
  EXPECT_NE(message(p).find("friction_coefficient"), std::string::npos);
  p = {};
  p.torque_max_Nm = -200.0;
  EXPECT_NE(message(p).find("torque_max_Nm"), std::string::npos);
  p = {};
  p.normal_force_max_N = 0.0;
  EXPECT_NE(message(p).find("normal_force_max_N"), std::string::npos);
  p = {};
  p.qdd_weight = -1.0;
  EXPECT_THROW(DynWbc{p}, std::invalid_argument);
}

TEST(WbcDyn, RebuildEachTickKeepsSizesAndRejectsBadSizes) {
  std::mt19937_64 rng(21);
  FloatingBaseState s = random_state(rng, 10, 4, {0.0, 0.0, 90.0});
  DynWbc dyn;
  const VectorXd qdd = VectorXd::Zero(s.nv());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(dyn.solve(s, qdd).status, QpStatus::Optimal);
    EXPECT_EQ(dyn.problem().H.rows(), 40);
    EXPECT_EQ(dyn.problem().A_eq.rows(), 18);
    EXPECT_EQ(dyn.problem().A_in.rows(), 44);
  }
  EXPECT_THROW(dyn.solve(s, VectorXd::Zero(5)), std::invalid_argument);
}

TEST(WbcDyn, EliminatedContactAccelerationsGiveTheSameOptimum) {
  int compared = 0;
  for (int seed = 0; seed < 12; ++seed) {
    std::mt19937_64 rng(300 + seed);
    // Alternate standing-like problems and ones with active pyramid / torque bounds.
    const bool active = seed % 2 == 1;
    FloatingBaseState s = random_state(rng, 10, 4, active ? Eigen::Vector3d(60.0, -45.0, 80.0)
                                                          : Eigen::Vector3d(3.0, 1.0, 80.0));
    const VectorXd qdd_wbc = gauss(rng, s.nv(), 1);
    DynWbcParams full;
    full.friction_coefficient = 0.3;
    if (active) full.torque_max_Nm = 30.0;
    full.rigid_contacts = seed % 4 == 3;
    DynWbcParams red = full;
    red.eliminate_contact_accelerations = true;
    DynWbc a(full), b(red);
    const DynWbcResult ra = a.solve(s, qdd_wbc);
    const DynWbcResult& rb = b.solve(s, qdd_wbc);
    if (ra.status != QpStatus::Optimal) continue;
    ++compared;
    ASSERT_EQ(rb.status, QpStatus::Optimal) << rb.message;
    EXPECT_EQ(b.problem().H.rows(), 28);
    const double scale = 1.0 + ra.tau_wbc_Nm.norm() + ra.contact_forces_N.norm();
    EXPECT_LT((ra.tau_wbc_Nm - rb.tau_wbc_Nm).norm(), 1e-7 * scale) << "seed " << seed;
    EXPECT_LT((ra.contact_forces_N - rb.contact_forces_N).norm(), 1e-7 * scale) << "seed " << seed;
    EXPECT_LT((ra.delta_qdd - rb.delta_qdd).norm(), 1e-7 * scale) << "seed " << seed;
    EXPECT_LT((ra.contact_accelerations_mps2 - rb.contact_accelerations_mps2).norm(), 1e-7 * scale);
    EXPECT_NEAR(ra.objective, rb.objective, 1e-8 * (1.0 + ra.objective)) << "seed " << seed;
    if (active) {
      EXPECT_GT(rb.active_constraints, 0);
    }
    expect_consistent(s, qdd_wbc, rb, 1e-8);
  }
  EXPECT_GE(compared, 9);
}

}  // namespace
}  // namespace phd::ctrl
