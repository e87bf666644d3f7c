// SPDX-License-Identifier: BSD-3-Clause
// KinWBC (prioritised inverse kinematics) and the truncated pseudo-inverse, on random Jacobians.
#include <gtest/gtest.h>

#include "random_matrices.h"

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "controllers/kin_wbc.h"
#include "controllers/pseudo_inverse.h"

namespace phd::ctrl {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

using test::gauss;

KinTask random_task(std::mt19937_64& rng, const std::string& name, int m, int nv) {
  return {name, gauss(rng, m, nv), gauss(rng, m, 1), gauss(rng, m, 1), gauss(rng, m, 1), gauss(rng, m, 1)};
}

// Reference pseudo-inverse through Eigen's SVD with the same absolute cut.
MatrixXd svd_pinv(const MatrixXd& J, double thr) {
  Eigen::JacobiSVD<MatrixXd> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  VectorXd s = svd.singularValues();
  MatrixXd Sinv = MatrixXd::Zero(J.cols(), J.rows());
  for (int i = 0; i < s.size(); ++i)
    if (s[i] >= thr) Sinv(i, i) = 1.0 / s[i];
  return svd.matrixV() * Sinv * svd.matrixU().transpose();
}

TEST(WbcPseudoInverse, MatchesSvdForWideTallAndRankDeficient) {
  std::mt19937_64 rng(7);
  PseudoInverse p;
  MatrixXd out;
  for (auto [r, c, rank] : std::vector<std::tuple<int, int, int>>{{3, 16, 3}, {12, 16, 10}, {16, 5, 5}, {9, 6, 4}}) {
    const MatrixXd J = gauss(rng, r, rank) * gauss(rng, rank, c);  // rank-`rank` matrix
    const int kept = p.compute(J, 1e-6, out);
    EXPECT_EQ(kept, rank) << r << "x" << c;
    const MatrixXd ref = svd_pinv(J, 1e-6);
    EXPECT_LT((out - ref).norm(), 1e-8 * ref.norm()) << r << "x" << c;
    // Moore-Penrose identities.
    EXPECT_LT((J * out * J - J).norm(), 1e-9 * J.norm());
    EXPECT_LT((out * J * out - out).norm(), 1e-9 * out.norm());
  }
}

// Full-rank, well-conditioned matrices take the Cholesky path and give the SVD's pseudo-inverse; one
// whose smallest singular value is just above the threshold keeps full rank through the eigen path.
TEST(WbcPseudoInverse, FullRankFastPathMatchesSvd) {
  std::mt19937_64 rng(5);
  PseudoInverse p;
  MatrixXd out;
  for (auto [r, c] : {std::pair{3, 16}, std::pair{10, 16}, std::pair{16, 10}, std::pair{6, 6}}) {
    const MatrixXd J = gauss(rng, r, c);
    EXPECT_EQ(p.compute(J, 1e-6, out), std::min(r, c));
    EXPECT_TRUE(p.last_was_fast_path()) << r << "x" << c;
    const MatrixXd ref = svd_pinv(J, 1e-6);
    EXPECT_LT((out - ref).norm(), 1e-10 * ref.norm()) << r << "x" << c;
    const Eigen::JacobiSVD<MatrixXd> svd(J);
    EXPECT_NEAR(p.smallest_kept_singular_value(), svd.singularValues()(std::min(r, c) - 1), 1e-10);
  }
  // Three singular values of 1e-3, threshold 0.9e-3: the bound lambda_min / 3 = 3.3e-7 is below
  // threshold^2 = 8.1e-7, so the eigen path decides, and keeps all three.
  MatrixXd J = MatrixXd::Zero(3, 5);
  J(0, 0) = 1e-3;
  J(1, 1) = 1e-3;
  J(2, 2) = 1e-3;
  EXPECT_EQ(p.compute(J, 0.9e-3, out), 3);
  EXPECT_FALSE(p.last_was_fast_path());
  EXPECT_NEAR(out(0, 0), 1e3, 1e-9);
  EXPECT_NEAR(p.smallest_kept_singular_value(), 1e-3, 1e-15);
}

TEST(WbcPseudoInverse, AllBelowThresholdGivesRankZero) {
  std::mt19937_64 rng(6);
  const MatrixXd J = 1e-7 * gauss(rng, 10, 16);  // |J|_F ~ 1.3e-6 < threshold
  PseudoInverse p;
  MatrixXd out;
  EXPECT_EQ(p.compute(J, 1e-4, out), 0);
  EXPECT_EQ(out.rows(), 16);
  EXPECT_EQ(out.cols(), 10);
  EXPECT_EQ(out.norm(), 0.0);
  EXPECT_EQ(p.smallest_kept_singular_value(), 0.0);
}

TEST(WbcPseudoInverse, DropsSmallSingularValues) {
  MatrixXd J = MatrixXd::Zero(2, 3);
  J(0, 0) = 2.0;
  J(1, 1) = 1e-6;  // below the threshold: dropped, not inverted to 1e6
  PseudoInverse p;
  MatrixXd out;
  EXPECT_EQ(p.compute(J, 1e-4, out), 1);
  EXPECT_NEAR(out(0, 0), 0.5, 1e-15);
  EXPECT_EQ(out(1, 1), 0.0);
  EXPECT_DOUBLE_EQ(p.smallest_kept_singular_value(), 2.0);
}

struct Levels {
  MatrixXd Jc;
  VectorXd Jc_dot_qdot, qdot;
  std::vector<KinTask> tasks;
};

Levels random_levels(std::mt19937_64& rng, int nv) {
  Levels l;
  l.Jc = gauss(rng, 6, nv);
  l.Jc_dot_qdot = gauss(rng, 6, 1);
  l.qdot = gauss(rng, nv, 1);
  l.tasks.push_back(random_task(rng, "com", 3, nv));
  l.tasks.push_back(random_task(rng, "torso", 3, nv));
  l.tasks.push_back(random_task(rng, "posture", 10, nv));
  return l;
}

TEST(WbcKin, HigherTasksExactAndUndisturbedByLowerOnes) {
  const int nv = 16;
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(100 + seed);
    Levels l = random_levels(rng, nv);
    KinWbc kin;
    KinWbcResult out;
    kin.compute(l.Jc, l.Jc_dot_qdot, l.qdot, l.tasks, VectorXd::Zero(nv), out);
    const double tol = 1e-9;
    // Contact constraint: no contact velocity or acceleration, no contact displacement.
    EXPECT_LT((l.Jc * out.delta_q).norm(), tol);
    EXPECT_LT((l.Jc * out.qd).norm(), tol);
    EXPECT_LT((l.Jc * out.qdd + l.Jc_dot_qdot).norm(), tol);
    // The two Cartesian tasks fit in the 10 free directions: both achieved exactly.
    for (int t = 0; t < 2; ++t) {
      const KinTask& k = l.tasks[t];
      EXPECT_LT((k.J * out.delta_q - k.error).norm(), tol) << "task " << t;
      EXPECT_LT((k.J * out.qd - k.xd_des).norm(), tol) << "task " << t;
      EXPECT_LT((k.J * out.qdd + k.Jdot_qdot - k.xdd_cmd).norm(), tol) << "task " << t;
    }
    EXPECT_EQ(out.contact_rank, 6);
    EXPECT_EQ(out.task_rank, (std::vector<int>{3, 3, 4}));  // posture only gets 16 - 12 directions

    // Change every reference of the lowest task: nothing the higher levels see moves.
    Levels l2 = l;
    std::mt19937_64 rng2(999 + seed);
    l2.tasks[2] = random_task(rng2, "posture", 10, nv);
    KinWbcResult out2;
    kin.compute(l2.Jc, l2.Jc_dot_qdot, l2.qdot, l2.tasks, VectorXd::Zero(nv), out2);
    EXPECT_GT((out2.delta_q - out.delta_q).norm(), 1e-3);  // the lower task does act
    for (int t = 0; t < 2; ++t) {
      const MatrixXd& J = l.tasks[t].J;
      EXPECT_LT((J * (out2.delta_q - out.delta_q)).norm(), tol);
      EXPECT_LT((J * (out2.qd - out.qd)).norm(), tol);
      EXPECT_LT((J * (out2.qdd - out.qdd)).norm(), tol);
    }
    EXPECT_LT((l.Jc * out2.delta_q).norm(), tol);
  }
}

// A selection task (unit rows, e.g. joint posture [0 I]) takes KinWBC's row-picking path; the same task
// written as 2 [0 I] with doubled references (the same constraint, through the matrix products) must give
// the same result to round-off, with some null space left for it (a 6-row contact).
TEST(WbcKin, SelectionTaskMatchesTheProductPath) {
  const int nv = 16, n = 10;
  for (int seed = 0; seed < 10; ++seed) {
    std::mt19937_64 rng(300 + seed);
    Levels l = random_levels(rng, nv);
    l.tasks.pop_back();
    l.tasks.resize(1);  // contact (6 rows) and one 3-row task: 7 directions left for the posture
    KinTask posture = random_task(rng, "posture", n, nv);
    posture.J.setZero();
    posture.J.rightCols(n).setIdentity();
    KinTask doubled = posture;
    doubled.J *= 2.0;
    doubled.error *= 2.0;
    doubled.xd_des *= 2.0;
    doubled.Jdot_qdot *= 2.0;
    doubled.xdd_cmd *= 2.0;
    std::vector<KinTask> a = l.tasks, b = l.tasks;
    a.push_back(posture);
    b.push_back(doubled);
    a.push_back(random_task(rng, "below", 2, nv));  // a task after it: the N update is exercised too
    b.push_back(a.back());
    KinWbc kin;
    KinWbcResult ra, rb;
    kin.compute(l.Jc, l.Jc_dot_qdot, l.qdot, a, VectorXd::Zero(nv), ra);
    kin.compute(l.Jc, l.Jc_dot_qdot, l.qdot, b, VectorXd::Zero(nv), rb);
    EXPECT_EQ(ra.task_rank, rb.task_rank);
    EXPECT_EQ(ra.task_rank[1], 7);
    EXPECT_LT((ra.delta_q - rb.delta_q).norm(), 1e-10 * (1.0 + ra.delta_q.norm()));
    EXPECT_LT((ra.qd - rb.qd).norm(), 1e-10 * (1.0 + ra.qd.norm()));
    EXPECT_LT((ra.qdd - rb.qdd).norm(), 1e-10 * (1.0 + ra.qdd.norm()));
  }
}

TEST(WbcKin, ConflictingLowerTaskIsBlocked) {
  const int nv = 16;
  std::mt19937_64 rng(3);
  Levels l = random_levels(rng, nv);
  l.tasks.resize(1);
  KinTask copy = l.tasks[0];
  copy.name = "conflict";
  copy.error *= -5.0;  // same Jacobian, other target
  KinWbc kin;
  KinWbcResult one, two;
  kin.compute(l.Jc, l.Jc_dot_qdot, l.qdot, l.tasks, VectorXd::Zero(nv), one);
  l.tasks.push_back(copy);
  kin.compute(l.Jc, l.Jc_dot_qdot, l.qdot, l.tasks, VectorXd::Zero(nv), two);
  EXPECT_EQ(two.task_rank[1], 0);
  EXPECT_LT((two.delta_q - one.delta_q).norm(), 1e-9);
  EXPECT_LT((l.tasks[0].J * two.delta_q - l.tasks[0].error).norm(), 1e-9);
}

TEST(WbcKin, InitialOffsetIsKeptWhereNoTaskActs) {
  const int nv = 8;
  std::mt19937_64 rng(5);
  std::vector<KinTask> tasks{random_task(rng, "a", 3, nv)};
  const VectorXd dq0 = gauss(rng, nv, 1);
  KinWbc kin;
  KinWbcResult out;
  kin.compute(MatrixXd(0, nv), VectorXd(0), VectorXd::Zero(nv), tasks, dq0, out);
  // The task is achieved, and the offset survives in the task's null space.
  EXPECT_LT((tasks[0].J * out.delta_q - tasks[0].error).norm(), 1e-10);
  const MatrixXd N = MatrixXd::Identity(nv, nv) - svd_pinv(tasks[0].J, 1e-9) * tasks[0].J;
  EXPECT_LT((N * (out.delta_q - dq0)).norm(), 1e-10);
}

TEST(WbcKin, RejectsInconsistentSizes) {
  KinWbc kin;
  KinWbcResult out;
  std::vector<KinTask> tasks{{"bad", MatrixXd::Zero(3, 7), VectorXd::Zero(3), VectorXd::Zero(3), VectorXd::Zero(3),
                              VectorXd::Zero(3)}};
  EXPECT_THROW(kin.compute(MatrixXd(0, 8), VectorXd(0), VectorXd::Zero(8), tasks, VectorXd::Zero(8), out),
               std::invalid_argument);
  KinWbcParams p;
  p.singular_value_threshold = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace phd::ctrl
