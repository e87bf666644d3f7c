// SPDX-License-Identifier: BSD-3-Clause
// Dense kernels for the whole-body controller's small matrices (sizes up to a few dozen).
//
// Eigen's general matrix product packs both operands into blocks before its kernel runs; at the
// whole-body sizes (16 x 10 x 16, 3 x 16 x 16) the packing costs as much as the arithmetic, and these
// plain loops, which the compiler vectorises along contiguous columns, take about half the time
// (measured with Google Benchmark: 16x10x16 0.62 vs 1.08 us, 3x16x16 0.28 vs 0.70 us). Same products;
// only the order of the floating-point sums differs from Eigen's (results agree to rounding).
//
//   mul_add(C, A, B, a)      C += a A B      (axpy form over C's columns)
//   dot4(a, b, k)            a . b with four partial sums (the dot forms below use it)
//   mul_tn_add(C, A, B, a)   C += a A' B     (dot form: A's and B's columns are contiguous)
//   mul_nt_add(C, A, B, a)   C += a A B'
//   gram_tn_add(C, A, a)     C += a A' A     (symmetric: the upper triangle's dots, mirrored)
//   gram_nt_add(C, A, a)     C += a A A'     (symmetric: the upper triangle's increments in axpy form,
//                            added to both triangles)
//   spd_inverse(G, L, Ginv)  Ginv = G^-1 through a lower Cholesky factor G = L L'; false (Ginv
//                            untouched) when a pivot is not positive, as Eigen's LLT reports failure.
//   cholesky_lower(G, L)     G = L L' (right-looking, axpy updates of the trailing columns)
//   invert_lower_in_place(L) L <- L^-1
//   lower_solve_in_place(L, X)  X <- L^-1 X (forward substitution, axpy form)
//   lu_solve(A, X, ratio)    X <- A^-1 X by LU with partial pivoting (A overwritten by its factors);
//                            false when some |U_ii| <= ratio max |U_ii| (singular to that ratio; a
//                            pivot spread, not a condition estimate).
//
// Operands are column-major with unit inner stride (matrices or their column blocks; anything else,
// e.g. A.transpose(), is copied into a temporary by Eigen::Ref); C must already have the product's
// size and must not alias A or B (checked: std::invalid_argument). Nothing is allocated once the
// outputs that are resized (L, Ginv) have their sizes.
#pragma once

#include <Eigen/Dense>

namespace phd::ctrl {

// a[0..k) . b[0..k) with four partial sums: four independent chains instead of one (the compiler may
// not reorder a floating-point sum itself). A fixed order, so results are reproducible.
inline double dot4(const double* __restrict a, const double* __restrict b, Eigen::Index k) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  Eigen::Index p = 0;
  for (; p + 4 <= k; p += 4) {
    s0 += a[p] * b[p];
    s1 += a[p + 1] * b[p + 1];
    s2 += a[p + 2] * b[p + 2];
    s3 += a[p + 3] * b[p + 3];
  }
  for (; p < k; ++p) s0 += a[p] * b[p];
  return (s0 + s1) + (s2 + s3);
}

using DenseRef = Eigen::Ref<Eigen::MatrixXd>;
using ConstDenseRef = Eigen::Ref<const Eigen::MatrixXd>;

void mul_add(DenseRef C, const ConstDenseRef& A, const ConstDenseRef& B, double alpha = 1.0);
void mul_tn_add(DenseRef C, const ConstDenseRef& A, const ConstDenseRef& B, double alpha = 1.0);
void mul_nt_add(DenseRef C, const ConstDenseRef& A, const ConstDenseRef& B, double alpha = 1.0);
void gram_tn_add(DenseRef C, const ConstDenseRef& A, double alpha = 1.0);
void gram_nt_add(DenseRef C, const ConstDenseRef& A, double alpha = 1.0);

// G [k x k] symmetric (lower triangle read); L [k x k] receives L^-1 (workspace); Ginv [k x k]
// symmetric. Returns false when a pivot is <= 0 or not finite.
bool spd_inverse(const ConstDenseRef& G, Eigen::MatrixXd& L, Eigen::MatrixXd& Ginv);
// Its pieces: G = L L' (L lower, zeros above; false as above), L <- L^-1, and X <- L^-1 X.
bool cholesky_lower(const ConstDenseRef& G, Eigen::MatrixXd& L);
void invert_lower_in_place(Eigen::MatrixXd& L);
void lower_solve_in_place(const Eigen::MatrixXd& L, DenseRef X);

// A [k x k] (overwritten: L below the diagonal, U on and above, rows permuted); X [k x r]. On false X
// is partly transformed and must not be used.
bool lu_solve(DenseRef A, DenseRef X, double pivot_ratio);

}  // namespace phd::ctrl
