// SPDX-License-Identifier: BSD-3-Clause
// The small dense kernels against Eigen's products and inverse.
#include "controllers/small_dense.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "tests/controllers/random_matrices.h"

namespace phd::ctrl {
namespace {

using test::gauss;

double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / std::max(1.0, b.norm()); }

TEST(SmallDense, ProductsMatchEigenOverShapesAndBlocks) {
  std::mt19937_64 rng(11);
  const int shapes[][3] = {{16, 10, 16}, {3, 16, 16}, {16, 3, 16}, {10, 16, 10}, {1, 1, 1}, {7, 0, 5}, {0, 4, 3}, {5, 9, 1}};
  for (const auto& s : shapes) {
    const int m = s[0], k = s[1], n = s[2];
    const Eigen::MatrixXd A = gauss(rng, m, k), B = gauss(rng, k, n), C0 = gauss(rng, m, n);
    Eigen::MatrixXd C = C0;
    mul_add(C, A, B, -0.5);
    EXPECT_LT(rel_err(C, C0 - 0.5 * A * B), 1e-14) << m << "x" << k << "x" << n;
    const Eigen::MatrixXd At = A.transpose(), Bt = B.transpose();
    C = C0;
    mul_tn_add(C, At, B, 2.0);
    EXPECT_LT(rel_err(C, C0 + 2.0 * A * B), 1e-14) << m << "x" << k << "x" << n;
    C = C0;
    mul_nt_add(C, A, Bt);
    EXPECT_LT(rel_err(C, C0 + A * B), 1e-14) << m << "x" << k << "x" << n;
    Eigen::MatrixXd G = Eigen::MatrixXd::Identity(k, k);
    gram_tn_add(G, A, 3.0);
    EXPECT_LT(rel_err(G, Eigen::MatrixXd::Identity(k, k) + 3.0 * A.transpose() * A), 1e-14) << m << "x" << k;
    EXPECT_EQ((G - G.transpose()).norm(), 0.0);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, m);
    gram_nt_add(H, A, 0.5);
    EXPECT_LT(rel_err(H, 0.5 * A * A.transpose()), 1e-14) << m << "x" << k;
    EXPECT_EQ((H - H.transpose()).norm(), 0.0);
  }
  // Blocks with an outer stride (columns and middle blocks of bigger matrices).
  const Eigen::MatrixXd big_a = gauss(rng, 20, 20), big_b = gauss(rng, 20, 20);
  Eigen::MatrixXd big_c = Eigen::MatrixXd::Zero(20, 20);
  mul_add(big_c.block(2, 3, 6, 5), big_a.block(1, 1, 6, 4), big_b.block(4, 2, 4, 5));
  EXPECT_LT(rel_err(big_c.block(2, 3, 6, 5), big_a.block(1, 1, 6, 4) * big_b.block(4, 2, 4, 5)), 1e-14);
  EXPECT_EQ(big_c.leftCols(3).norm(), 0.0);  // nothing written outside the block
  // The symmetric products into a corner block (DynWBC's H) from a block operand, and onto a
  // non-symmetric C: both triangles get the increment.
  Eigen::MatrixXd big_h = gauss(rng, 20, 20);
  const Eigen::MatrixXd h0 = big_h;
  gram_tn_add(big_h.topLeftCorner(7, 7), big_a.block(3, 2, 5, 7), 2.0);
  const Eigen::MatrixXd a57 = big_a.block(3, 2, 5, 7);
  EXPECT_LT(rel_err(big_h.topLeftCorner(7, 7), h0.topLeftCorner(7, 7) + 2.0 * a57.transpose() * a57), 1e-14);
  EXPECT_EQ((big_h - h0).rightCols(13).norm(), 0.0);
  big_h = h0;
  gram_nt_add(big_h.block(1, 1, 5, 5), big_a.block(3, 2, 5, 7), -1.0);
  EXPECT_LT(rel_err(big_h.block(1, 1, 5, 5), h0.block(1, 1, 5, 5) - a57 * a57.transpose()), 1e-14);
  // Forward substitution with a lower factor, and the factor's inverse.
  Eigen::MatrixXd L = gauss(rng, 6, 6).triangularView<Eigen::Lower>();
  L.diagonal().array() += 4.0;
  Eigen::MatrixXd X = gauss(rng, 6, 3);
  const Eigen::MatrixXd X0 = X;
  lower_solve_in_place(L, X);
  EXPECT_LT(rel_err(L * X, X0), 1e-13);
  Eigen::MatrixXd Li = L;
  invert_lower_in_place(Li);
  EXPECT_LT((L * Li - Eigen::MatrixXd::Identity(6, 6)).norm(), 1e-13);
  EXPECT_EQ(Li.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().norm(), 0.0);
  const Eigen::MatrixXd G = L * L.transpose();
  Eigen::MatrixXd Lg;
  ASSERT_TRUE(cholesky_lower(G, Lg));
  EXPECT_EQ(Lg.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().norm(), 0.0);
  EXPECT_GT(Lg.diagonal().minCoeff(), 0.0);
  EXPECT_LT(rel_err(Lg * Lg.transpose(), G), 1e-14);
}

TEST(SmallDense, SizeMismatchAndAliasingAreRejected) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Ones(3, 4), B = Eigen::MatrixXd::Ones(4, 2), C = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_THROW(mul_add(C, A, B), std::invalid_argument);
  Eigen::MatrixXd S = Eigen::MatrixXd::Ones(4, 4);
  EXPECT_THROW(mul_add(S, S, S), std::invalid_argument);
  EXPECT_THROW(mul_tn_add(S.block(0, 0, 2, 2), S.rightCols(2), S.leftCols(2)), std::invalid_argument);
  EXPECT_NO_THROW(mul_add(S.leftCols(2), S.rightCols(2).topRows(4), Eigen::MatrixXd::Ones(2, 2)));
}

TEST(SmallDense, SpdInverseMatchesEigenAndRejectsIndefinite) {
  std::mt19937_64 rng(12);
  Eigen::MatrixXd U, Ginv;
  for (int k : {1, 2, 3, 6, 10, 16}) {
    const Eigen::MatrixXd X = gauss(rng, k, k + 3);
    const Eigen::MatrixXd G = X * X.transpose();
    ASSERT_TRUE(spd_inverse(G, U, Ginv)) << k;
    const Eigen::MatrixXd ref = G.llt().solve(Eigen::MatrixXd::Identity(k, k));
    EXPECT_LT(rel_err(Ginv, ref), 1e-10) << k;
    EXPECT_LT((G * Ginv - Eigen::MatrixXd::Identity(k, k)).norm(), 1e-10) << k;
    EXPECT_EQ((Ginv - Ginv.transpose()).norm(), 0.0);
  }
  Eigen::MatrixXd indefinite = Eigen::MatrixXd::Identity(3, 3);
  indefinite(2, 2) = -1.0;
  Ginv = Eigen::MatrixXd::Constant(3, 3, 7.0);
  EXPECT_FALSE(spd_inverse(indefinite, U, Ginv));
  EXPECT_EQ(Ginv(0, 0), 7.0);  // untouched on failure
  Eigen::MatrixXd singular = Eigen::MatrixXd::Ones(2, 2);
  EXPECT_FALSE(spd_inverse(singular, U, Ginv));
  Eigen::MatrixXd nan = Eigen::MatrixXd::Identity(2, 2);
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(spd_inverse(nan, U, Ginv));
}

TEST(SmallDense, LuSolveMatchesEigenAndRejectsSingular) {
  std::mt19937_64 rng(13);
  for (int k : {1, 3, 5, 10}) {
    const Eigen::MatrixXd A = gauss(rng, k, k), X = gauss(rng, k, 6);
    Eigen::MatrixXd LU = A, Y = X;
    ASSERT_TRUE(lu_solve(LU, Y, 1e-12)) << k;
    EXPECT_LT(rel_err(A * Y, X), 1e-12) << k;
    EXPECT_LT(rel_err(Y, A.partialPivLu().solve(X)), 1e-10) << k;
  }
  Eigen::MatrixXd S = gauss(rng, 4, 4);
  S.col(3) = 2.0 * S.col(1);
  Eigen::MatrixXd Y = gauss(rng, 4, 2);
  EXPECT_FALSE(lu_solve(S, Y, 1e-9));
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(3, 3), W = Eigen::MatrixXd::Ones(3, 1);
  EXPECT_FALSE(lu_solve(Z, W, 0.0));
  Eigen::MatrixXd wrong = Eigen::MatrixXd::Ones(3, 3), Xw = Eigen::MatrixXd::Ones(2, 1);
  EXPECT_THROW(lu_solve(wrong, Xw, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace phd::ctrl
