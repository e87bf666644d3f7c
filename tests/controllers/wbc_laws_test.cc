// SPDX-License-Identifier: BSD-3-Clause
// Joint laws of the WBC (eq. 21, 23, 25) and the mass-dependent damping matrix (eq. 3-6).
#include <gtest/gtest.h>

#include "random_matrices.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "controllers/mass_dependent_damping.h"
#include "controllers/wbc_laws.h"

namespace phd::ctrl {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

using test::gauss;

TEST(WbcLaws, PhdAccelerationLawMatchesEq23ByHand) {
  JointLawParams law;
  law.type = JointLawType::Phd;
  law.phd = {PhdParams{100.0, 0.3, 0.5, 0.05}, PhdParams{40.0, 0.6, 0.0, 0.0}, PhdParams{10.0, 0.0, 0.0, 1.0}};
  ASSERT_NO_THROW(law.validate(3, "acceleration_law", true));
  const VectorXd dq = (VectorXd(3) << 0.1, -0.2, 0.05).finished();
  const VectorXd dqd = (VectorXd(3) << -0.3, 0.7, 0.0).finished();
  VectorXd spring, damping;
  joint_law_feedback(law, dq, dqd, spring, damping);
  // Eq. 23: k dq + (k beta |dq| + n) dqd / (|dqd| + d)
  EXPECT_DOUBLE_EQ(spring[0], 100.0 * 0.1);
  EXPECT_DOUBLE_EQ(damping[0], (100.0 * 0.3 * 0.1 + 0.5) * -0.3 / (0.3 + 0.05));
  EXPECT_DOUBLE_EQ(spring[1] + damping[1], 40.0 * -0.2 + (40.0 * 0.6 * 0.2) * 1.0);  // d = 0: sign(dqd)
  EXPECT_DOUBLE_EQ(damping[2], 0.0);  // dqd = 0
  EXPECT_DOUBLE_EQ(spring[2], 0.5);
}

TEST(WbcLaws, PdLawAndValidation) {
  JointLawParams law = JointLawParams::uniform_pd(2, 150.0, 12.0);
  const VectorXd dq = (VectorXd(2) << 0.2, -0.1).finished();
  const VectorXd dqd = (VectorXd(2) << 1.0, 0.5).finished();
  VectorXd s, d;
  joint_law_feedback(law, dq, dqd, s, d);
  EXPECT_DOUBLE_EQ(s[0], 30.0);
  EXPECT_DOUBLE_EQ(d[1], 6.0);
  auto message = [](const JointLawParams& l, int n, bool acc) {
    try {
      l.validate(n, "torque_law", acc);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(law, 2, false), "");
  EXPECT_NE(message(law, 3, false).find("torque_law.pd: expected 3 entries"), std::string::npos);
  law.pd[1].b_Nms_per_rad = -1.0;
  EXPECT_NE(message(law, 2, false).find("torque_law.pd[1].b_Nms_per_rad"), std::string::npos);
  JointLawParams mdd = JointLawParams::uniform_pd(2, 100.0, 0.0);
  mdd.type = JointLawType::MassDependentDamping;
  EXPECT_EQ(message(mdd, 2, false), "");
  EXPECT_NE(message(mdd, 2, true).find("acceleration level"), std::string::npos);
  mdd.pd[0].k_Nm_per_rad = 0.0;
  EXPECT_NE(message(mdd, 2, false).find("positive definite"), std::string::npos);
  EXPECT_EQ(joint_law_type_from_string("phd"), JointLawType::Phd);
  EXPECT_THROW(joint_law_type_from_string("pid"), std::invalid_argument);
}

// Matrix square root through Eigen's own routine, for the literal eq. 4-6.
MatrixXd sqrtm(const MatrixXd& A) {
  Eigen::SelfAdjointEigenSolver<MatrixXd> e(A);
  return e.operatorSqrt();
}

TEST(WbcMassDependentDamping, OneDofIsTwoZetaSqrtKm) {
  MassDependentDampingParams p;
  p.zeta = 0.35;
  MassDependentDamping mdd(p);
  MatrixXd B;
  for (double m : {0.66, 4.56}) {
    ASSERT_TRUE(mdd.compute(MatrixXd::Constant(1, 1, m), MatrixXd(0, 1), MatrixXd::Identity(1, 1),
                            MatrixXd::Constant(1, 1, 20.0), B));
    EXPECT_NEAR(B(0, 0), 2.0 * 0.35 * std::sqrt(20.0 * m), 1e-12);
  }
}

TEST(WbcMassDependentDamping, SymmetricPositiveDefiniteAndEq4To6Literally) {
  for (int seed = 0; seed < 10; ++seed) {
    std::mt19937_64 rng(seed);
    const int nv = 16, n = 10;
    const MatrixXd A = gauss(rng, nv, nv);
    const MatrixXd M = A * A.transpose() / nv + MatrixXd::Identity(nv, nv);
    const MatrixXd Jc = gauss(rng, 3, nv);  // one point contact: joint space keeps 10 free directions
    MatrixXd Je = MatrixXd::Zero(n, nv);
    Je.rightCols(n).setIdentity();
    const VectorXd k = (gauss(rng, n, 1).array().abs() * 100.0 + 10.0).matrix();
    const MatrixXd K = k.asDiagonal();
    MassDependentDampingParams p;
    p.zeta = 0.6;
    MassDependentDamping mdd(p);
    MatrixXd B;
    ASSERT_TRUE(mdd.compute(M, Jc, Je, K, B));
    EXPECT_TRUE(mdd.task_inertia_was_definite());
    EXPECT_LT((B - B.transpose()).norm(), 1e-12 * B.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(B).eigenvalues().minCoeff(), 0.0);
    // Literal eq. 3-6 in the test.
    const MatrixXd Minv = M.inverse();
    const MatrixXd Linv = Minv - Minv * Jc.transpose() * (Jc * Minv * Jc.transpose()).inverse() * Jc * Minv;
    const MatrixXd Mc = (Je * Linv * Je.transpose()).inverse();
    const MatrixXd L = Mc.llt().matrixL();
    const MatrixXd Li = L.inverse();
    const MatrixXd W = sqrtm(Li * K * Li.transpose());
    const MatrixXd B_ref = 2.0 * L * 0.6 * W * L.transpose();
    EXPECT_LT((B - B_ref).norm(), 1e-9 * B_ref.norm());
    // Every mode of M_c xdd + B xd + K x = 0 has damping ratio zeta: in y = L' x, L^-1 B L^-T = 2 zeta W.
    EXPECT_LT((Li * B * Li.transpose() - 2.0 * 0.6 * W).norm(), 1e-9 * W.norm());
  }
}

// DRACO-like contacts: two feet, each a rigid body touched at toe and heel -> J_c 12 x 16 of rank 10
// and a joint-space M_c that is singular (both feet down leave 6 free directions).
TEST(WbcMassDependentDamping, RankDeficientLineFeetContacts) {
  std::mt19937_64 rng(42);
  const int nv = 16, n = 10;
  const MatrixXd A = gauss(rng, nv, nv);
  const MatrixXd M = A * A.transpose() / nv + MatrixXd::Identity(nv, nv);
  MatrixXd Jc(12, nv);
  for (int foot = 0; foot < 2; ++foot) {
    const MatrixXd Jb = gauss(rng, 6, nv);  // foot twist [w; v]
    for (int pt = 0; pt < 2; ++pt) {
      const Eigen::Vector3d r(pt == 0 ? 0.08 : -0.05, 0.0, -0.074);
      Eigen::Matrix3d rx;
      rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
      Jc.middleRows(6 * foot + 3 * pt, 3) = Jb.bottomRows(3) - rx * Jb.topRows(3);  // v + w x r
    }
  }
  ASSERT_EQ(Eigen::FullPivLU<MatrixXd>(Jc).rank(), 10);
  MatrixXd Je = MatrixXd::Zero(n, nv);
  Je.rightCols(n).setIdentity();
  // A diagonal stiffness (the controller's, square roots taken entry by entry) and a full one.
  const MatrixXd Q = Eigen::HouseholderQR<MatrixXd>(gauss(rng, n, n)).householderQ();
  const VectorXd k_diag = VectorXd::LinSpaced(n, 50.0, 300.0);
  for (const MatrixXd& K :
       {MatrixXd(100.0 * MatrixXd::Identity(n, n)), MatrixXd(Q * k_diag.asDiagonal() * Q.transpose())}) {
    SCOPED_TRACE(K.isDiagonal() ? "diagonal K" : "full K");
    MassDependentDamping mdd;
    MatrixXd B;
    ASSERT_TRUE(mdd.compute(M, Jc, Je, K, B));
    EXPECT_FALSE(mdd.task_inertia_was_definite());
    EXPECT_TRUE(B.allFinite());
    EXPECT_LT((B - B.transpose()).norm(), 1e-10 * B.norm());
    const VectorXd ev = Eigen::SelfAdjointEigenSolver<MatrixXd>(B).eigenvalues();
    EXPECT_GT(ev.minCoeff(), -1e-9 * ev.maxCoeff());  // semi-definite
    // Constrained Lambda^-1: no contact velocity is reachable, J_c Lambda^-1 = 0.
    EXPECT_LT((Jc * mdd.constrained_inverse_inertia()).norm(), 1e-9);
    // Geometric-mean identity of eq. 4-6, valid for singular M_c: B K^-1 B = (2 zeta)^2 M_c.
    const double z = mdd.params().zeta;
    EXPECT_LT((B * K.inverse() * B - 4.0 * z * z * mdd.task_inertia()).norm(), 1e-8 * mdd.task_inertia().norm());
    // B vanishes along joint motions the contacts forbid (null space of J_e Lambda^-1 J_e').
    const MatrixXd P = Je * mdd.constrained_inverse_inertia() * Je.transpose();
    Eigen::SelfAdjointEigenSolver<MatrixXd> pe(P);
    EXPECT_LT(pe.eigenvalues()(0), 1e-9 * pe.eigenvalues()(n - 1));
    EXPECT_LT((B * pe.eigenvectors().col(0)).norm(), 1e-6 * B.norm());
  }
}

// The null-space form (one small eigenproblem) against the general path of eq. 3-6, on line-foot
// contacts (rank-deficient J_c), a full-rank J_c, diagonal and full stiffness, and J_e = [0 I] or random.
TEST(WbcMassDependentDamping, NullSpaceFormMatchesTheGeneralPath) {
  std::mt19937_64 rng(77);
  const int nv = 16, n = 10;
  int used = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const MatrixXd A = gauss(rng, nv, nv);
    const MatrixXd M = A * A.transpose() / nv + MatrixXd::Identity(nv, nv);
    MatrixXd Jc;
    if (trial % 2 == 0) {
      Jc.resize(12, nv);
      for (int foot = 0; foot < 2; ++foot) {
        const MatrixXd Jb = gauss(rng, 6, nv);
        for (int pt = 0; pt < 2; ++pt) {
          const Eigen::Vector3d r(pt == 0 ? 0.08 : -0.05, 0.01 * trial, -0.074);
          Eigen::Matrix3d rx;
          rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
          Jc.middleRows(6 * foot + 3 * pt, 3) = Jb.bottomRows(3) - rx * Jb.topRows(3);
        }
      }
    } else if (trial % 4 == 1) {
      Jc = gauss(rng, 8, nv);  // full row rank: 8 free directions < 10 task rows
    } else {
      Jc = gauss(rng, 10, nv);  // the WBC's reduced line-foot rows: 10 x 16, full row rank
    }
    MatrixXd Je = MatrixXd::Zero(n, nv);
    Je.rightCols(n).setIdentity();
    if (trial % 4 == 3) Je = gauss(rng, n, nv);
    const MatrixXd Q = Eigen::HouseholderQR<MatrixXd>(gauss(rng, n, n)).householderQ();
    const MatrixXd K = trial % 3 == 0 ? MatrixXd(Q * VectorXd::LinSpaced(n, 40.0, 300.0).asDiagonal() * Q.transpose())
                                      : MatrixXd(VectorXd::LinSpaced(n, 20.0, 150.0).asDiagonal());
    MassDependentDampingParams general_params;
    general_params.null_space_form = false;
    MassDependentDamping fast, general(general_params);
    MatrixXd Bf, Bg;
    ASSERT_TRUE(fast.compute(M, Jc, Je, K, Bf)) << trial;
    ASSERT_TRUE(general.compute(M, Jc, Je, K, Bg)) << trial;
    EXPECT_FALSE(general.used_null_space_form());
    if (fast.used_null_space_form()) ++used;
    // Rank-deficient line-foot rows take the orthonormal QR basis; full row rank through the joint
    // columns, the joint-block basis [I; -J_j^-1 J_f].
    EXPECT_EQ(fast.null_space_basis_used(), trial % 2 == 0 ? MassDependentDamping::Basis::Orthonormal
                                                             : MassDependentDamping::Basis::JointBlock)
        << trial;
    EXPECT_LT((Bf - Bg).norm(), 1e-8 * Bg.norm()) << trial;
    EXPECT_LT((fast.task_inertia() - general.task_inertia()).norm(), 1e-8 * general.task_inertia().norm()) << trial;
    EXPECT_LT((fast.constrained_inverse_inertia() - general.constrained_inverse_inertia()).norm(),
              1e-9 * general.constrained_inverse_inertia().norm())
        << trial;
  }
  EXPECT_EQ(used, 12);
}

// A singular joint block (a stretched leg: two joint columns equal) falls back to the QR basis and
// still matches the general path.
TEST(WbcMassDependentDamping, SingularJointBlockFallsBackToTheQrBasis) {
  std::mt19937_64 rng(78);
  const int nv = 16, n = 10;
  const MatrixXd A = gauss(rng, nv, nv);
  const MatrixXd M = A * A.transpose() / nv + MatrixXd::Identity(nv, nv);
  MatrixXd Jc = gauss(rng, 10, nv);
  Jc.col(9) = Jc.col(8);
  MatrixXd Je = MatrixXd::Zero(n, nv);
  Je.rightCols(n).setIdentity();
  const MatrixXd K = VectorXd::LinSpaced(n, 20.0, 150.0).asDiagonal();
  MassDependentDampingParams gp;
  gp.null_space_form = false;
  MassDependentDamping fast, general(gp);
  MatrixXd Bf, Bg;
  ASSERT_TRUE(fast.compute(M, Jc, Je, K, Bf));
  ASSERT_TRUE(general.compute(M, Jc, Je, K, Bg));
  EXPECT_EQ(fast.null_space_basis_used(), MassDependentDamping::Basis::Orthonormal);
  EXPECT_LT((Bf - Bg).norm(), 1e-8 * Bg.norm());
}

// Near-degenerate contacts, swept towards singularity: a nearly singular joint block (a leg close to
// stretched) and two nearly dependent contact rows. Whatever basis or path the fast form takes, it gives
// the general path's B; and with a large truncation threshold (its eigenvalue fallbacks run) as well.
TEST(WbcMassDependentDamping, NearDegenerateContactsMatchTheGeneralPath) {
  const int nv = 16, n = 10;
  MatrixXd Je = MatrixXd::Zero(n, nv);
  Je.rightCols(n).setIdentity();
  const MatrixXd K = VectorXd::LinSpaced(n, 20.0, 150.0).asDiagonal();
  int joint_block = 0, orthonormal = 0, general_path = 0;
  for (double rel : {1e-6, 0.02, 0.2}) {
    for (int kind = 0; kind < 2; ++kind) {
      for (double eps : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-10, 1e-13}) {
        std::mt19937_64 rng(90 + kind);
        const MatrixXd A = gauss(rng, nv, nv);
        const MatrixXd M = A * A.transpose() / nv + MatrixXd::Identity(nv, nv);
        MatrixXd Jc = gauss(rng, 10, nv);
        const MatrixXd noise = gauss(rng, 10, nv);
        if (kind == 0) {
          Jc.col(9) = Jc.col(8) + eps * noise.col(0);  // joint block close to singular
        } else {
          Jc.row(9) = Jc.row(8) + eps * noise.row(0);  // two contact rows close to dependent
        }
        MassDependentDampingParams fp, gp;
        fp.singular_value_threshold = gp.singular_value_threshold = rel;
        gp.null_space_form = false;
        MassDependentDamping fast(fp), general(gp);
        MatrixXd Bf, Bg;
        ASSERT_TRUE(general.compute(M, Jc, Je, K, Bg));
        ASSERT_TRUE(fast.compute(M, Jc, Je, K, Bf));
        EXPECT_LT((Bf - Bg).norm(), 1e-8 * Bg.norm()) << "rel " << rel << " kind " << kind << " eps " << eps;
        switch (fast.null_space_basis_used()) {
          case MassDependentDamping::Basis::JointBlock: ++joint_block; break;
          case MassDependentDamping::Basis::Orthonormal: ++orthonormal; break;
          case MassDependentDamping::Basis::None: ++general_path; break;
        }
      }
    }
  }
  // Every route is exercised by the sweep.
  EXPECT_GT(joint_block, 0);
  EXPECT_GT(orthonormal, 0);
  EXPECT_GT(general_path, 0);
}

TEST(WbcMassDependentDamping, RejectsBadInput) {
  MassDependentDamping mdd;
  MatrixXd B = MatrixXd::Constant(1, 1, 7.0);
  EXPECT_FALSE(mdd.compute(-MatrixXd::Identity(2, 2), MatrixXd(0, 2), MatrixXd::Identity(2, 2),
                           MatrixXd::Identity(2, 2), B));
  EXPECT_EQ(B(0, 0), 7.0);
  // After a success, a failed compute leaves no intermediate results of either.
  ASSERT_TRUE(mdd.compute(4.0 * MatrixXd::Identity(2, 2), MatrixXd(0, 2), MatrixXd::Identity(2, 2),
                          MatrixXd::Identity(2, 2), B));
  EXPECT_TRUE(mdd.task_inertia_was_definite());
  EXPECT_EQ(mdd.task_inertia().size(), 4);
  MatrixXd nan_M = MatrixXd::Identity(2, 2);
  nan_M(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(mdd.compute(nan_M, MatrixXd(0, 2), MatrixXd::Identity(2, 2), MatrixXd::Identity(2, 2), B));
  EXPECT_FALSE(mdd.task_inertia_was_definite());
  EXPECT_EQ(mdd.task_inertia().size(), 0);
  EXPECT_EQ(mdd.constrained_inverse_inertia().size(), 0);
  // A stiffness that is not positive definite, diagonal or full, is rejected (it used to give B = 0).
  MatrixXd negK(2, 2);
  negK << -2.0, 0.5, 0.5, -1.0;
  EXPECT_FALSE(mdd.compute(MatrixXd::Identity(2, 2), MatrixXd(0, 2), MatrixXd::Identity(2, 2), negK, B));
  EXPECT_FALSE(mdd.compute(MatrixXd::Identity(2, 2), MatrixXd(0, 2), MatrixXd::Identity(2, 2),
                           -MatrixXd::Identity(2, 2), B));
  EXPECT_THROW(mdd.compute(MatrixXd::Identity(2, 2), MatrixXd(0, 2), MatrixXd::Identity(3, 2),
                           MatrixXd::Identity(2, 2), B),
               std::invalid_argument);
  MassDependentDampingParams p;
  p.zeta = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace phd::ctrl
