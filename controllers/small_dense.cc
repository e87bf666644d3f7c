// SPDX-License-Identifier: BSD-3-Clause
#include "controllers/small_dense.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace phd::ctrl {
namespace {

// Whether the memory of two operands overlaps (C must not alias an input).
bool overlaps(const double* a, Eigen::Index a_size, const double* b, Eigen::Index b_size) {
  return a_size > 0 && b_size > 0 && a < b + b_size && b < a + a_size;
}

Eigen::Index span(Eigen::Index rows, Eigen::Index cols, Eigen::Index outer) {
  return cols == 0 ? 0 : (cols - 1) * outer + rows;
}

void check(const char* what, const DenseRef& C, Eigen::Index rows, Eigen::Index cols, const ConstDenseRef& A,
           const ConstDenseRef& B, bool inner_ok) {
  if (!inner_ok || C.rows() != rows || C.cols() != cols) {
    throw std::invalid_argument(std::string(what) + ": inconsistent sizes (C " + std::to_string(C.rows()) + "x" +
                                std::to_string(C.cols()) + ", A " + std::to_string(A.rows()) + "x" +
                                std::to_string(A.cols()) + ", B " + std::to_string(B.rows()) + "x" +
                                std::to_string(B.cols()) + ")");
  }
  const Eigen::Index c = span(C.rows(), C.cols(), C.outerStride());
  if (overlaps(C.data(), c, A.data(), span(A.rows(), A.cols(), A.outerStride())) ||
      overlaps(C.data(), c, B.data(), span(B.rows(), B.cols(), B.outerStride()))) {
    throw std::invalid_argument(std::string(what) + ": the result aliases an operand");
  }
}

// c[0..m) += sum_p a_p[0..m) * b_p over k columns of A (outer stride lda), four at a time so that c is
// loaded and stored once per four columns; b(p) gives the scalar of column p.
template <class ScaleOf>
inline void axpy_columns(double* __restrict c, const double* __restrict a, Eigen::Index lda, Eigen::Index m,
                         Eigen::Index k, ScaleOf b) {
  Eigen::Index p = 0;
  for (; p + 4 <= k; p += 4) {
    const double b0 = b(p), b1 = b(p + 1), b2 = b(p + 2), b3 = b(p + 3);
    const double* __restrict a0 = a + p * lda;
    const double* __restrict a1 = a0 + lda;
    const double* __restrict a2 = a1 + lda;
    const double* __restrict a3 = a2 + lda;
    for (Eigen::Index i = 0; i < m; ++i) c[i] += (a0[i] * b0 + a1[i] * b1) + (a2[i] * b2 + a3[i] * b3);
  }
  for (; p < k; ++p) {
    const double bp = b(p);
    const double* __restrict ap = a + p * lda;
    for (Eigen::Index i = 0; i < m; ++i) c[i] += ap[i] * bp;
  }
}

}  // namespace

void mul_add(DenseRef C, const ConstDenseRef& A, const ConstDenseRef& B, double alpha) {
  check("mul_add", C, A.rows(), B.cols(), A, B, A.cols() == B.rows());
  const Eigen::Index m = A.rows(), k = A.cols(), n = B.cols();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* bj = B.col(j).data();
    axpy_columns(C.col(j).data(), A.data(), A.outerStride(), m, k, [&](Eigen::Index p) { return alpha * bj[p]; });
  }
}

void mul_tn_add(DenseRef C, const ConstDenseRef& A, const ConstDenseRef& B, double alpha) {
  check("mul_tn_add", C, A.cols(), B.cols(), A, B, A.rows() == B.rows());
  const Eigen::Index m = A.cols(), k = A.rows(), n = B.cols();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* b = B.col(j).data();
    double* c = C.col(j).data();
    for (Eigen::Index i = 0; i < m; ++i) c[i] += alpha * dot4(A.col(i).data(), b, k);
  }
}

void mul_nt_add(DenseRef C, const ConstDenseRef& A, const ConstDenseRef& B, double alpha) {
  check("mul_nt_add", C, A.rows(), B.rows(), A, B, A.cols() == B.cols());
  const Eigen::Index m = A.rows(), k = A.cols(), n = B.rows();
  const double* b = B.data();
  const Eigen::Index ldb = B.outerStride();
  for (Eigen::Index j = 0; j < n; ++j) {
    axpy_columns(C.col(j).data(), A.data(), A.outerStride(), m, k,
                 [&](Eigen::Index p) { return alpha * b[j + p * ldb]; });
  }
}

void gram_tn_add(DenseRef C, const ConstDenseRef& A, double alpha) {
  check("gram_tn_add", C, A.cols(), A.cols(), A, A, true);
  const Eigen::Index n = A.cols(), k = A.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* b = A.col(j).data();
    for (Eigen::Index i = 0; i <= j; ++i) {
      const double dot = dot4(A.col(i).data(), b, k);
      C(i, j) += alpha * dot;
      if (i != j) C(j, i) += alpha * dot;
    }
  }
}

void gram_nt_add(DenseRef C, const ConstDenseRef& A, double alpha) {
  check("gram_nt_add", C, A.rows(), A.rows(), A, A, true);
  const Eigen::Index m = A.rows(), k = A.cols();
  constexpr Eigen::Index kMax = 64;  // increments of one column kept on the stack
  if (m > kMax) {
    mul_nt_add(C, A, A, alpha);
    return;
  }
  double inc[kMax];
  for (Eigen::Index j = 0; j < m; ++j) {
    // inc[0..j] = alpha A(0:j, :) A(j, :)', the upper part of column j.
    for (Eigen::Index i = 0; i <= j; ++i) inc[i] = 0.0;
    for (Eigen::Index p = 0; p < k; ++p) {
      const double b = alpha * A(j, p);
      if (b == 0.0) continue;
      const double* a = A.col(p).data();
      for (Eigen::Index i = 0; i <= j; ++i) inc[i] += a[i] * b;
    }
    for (Eigen::Index i = 0; i < j; ++i) {
      C(i, j) += inc[i];
      C(j, i) += inc[i];
    }
    C(j, j) += inc[j];
  }
}

bool cholesky_lower(const ConstDenseRef& G, Eigen::MatrixXd& L) {
  const Eigen::Index k = G.rows();
  if (G.cols() != k) throw std::invalid_argument("cholesky_lower: G must be square");
  L.resize(k, k);
  for (Eigen::Index j = 0; j < k; ++j) {
    double* lj = L.col(j).data();
    for (Eigen::Index i = 0; i < j; ++i) lj[i] = 0.0;
    for (Eigen::Index i = j; i < k; ++i) lj[i] = G(i, j);
  }
  // Right-looking: column j is scaled by 1 / L(j, j), then the trailing columns c > j take their
  // axpy update L(c:, c) -= L(c:, j) L(c, j) (contiguous, independent of each other).
  for (Eigen::Index j = 0; j < k; ++j) {
    double* __restrict lj = L.col(j).data();
    const double pivot = lj[j];
    if (!(pivot > 0.0) || !std::isfinite(pivot)) return false;
    const double d = std::sqrt(pivot), inv = 1.0 / d;
    lj[j] = d;
    for (Eigen::Index i = j + 1; i < k; ++i) lj[i] *= inv;
    for (Eigen::Index c = j + 1; c < k; ++c) {
      double* __restrict lc = L.col(c).data();
      const double f = lj[c];
      for (Eigen::Index i = c; i < k; ++i) lc[i] -= lj[i] * f;
    }
  }
  return true;
}

void invert_lower_in_place(Eigen::MatrixXd& L) {
  const Eigen::Index k = L.rows();
  // Columns from the right: with L = [l_jj 0; l21 L22], L^-1 = [1/l_jj 0; -L22^-1 l21 / l_jj  L22^-1],
  // and columns > j already hold L22^-1. Entry i of column j reads l21_p for p <= i only, so the
  // column is rewritten from the bottom up.
  for (Eigen::Index j = k - 1; j >= 0; --j) {
    double* x = L.col(j).data();
    const double dj = 1.0 / x[j];
    for (Eigen::Index i = k - 1; i > j; --i) {
      double s = 0.0;
      for (Eigen::Index p = j + 1; p <= i; ++p) s += L(i, p) * x[p];
      x[i] = -s * dj;
    }
    x[j] = dj;
  }
}

void lower_solve_in_place(const Eigen::MatrixXd& L, DenseRef X) {
  const Eigen::Index k = L.rows();
  if (L.cols() != k || X.rows() != k) throw std::invalid_argument("lower_solve_in_place: L must be [k x k] and X [k x r]");
  // L x = b forward in axpy form, all right-hand sides together: row p is scaled by 1 / L(p, p) (one
  // division per row), then x(p+1:) -= x_p L(p+1:, p) for every column (L's column p stays in cache).
  const Eigen::Index r = X.cols();
  for (Eigen::Index p = 0; p < k; ++p) {
    const double* __restrict l = L.col(p).data();
    const double inv = 1.0 / l[p];
    for (Eigen::Index c = 0; c < r; ++c) {
      double* __restrict x = X.col(c).data();
      const double xp = x[p] * inv;
      x[p] = xp;
      if (xp == 0.0) continue;
      for (Eigen::Index i = p + 1; i < k; ++i) x[i] -= l[i] * xp;
    }
  }
}

bool spd_inverse(const ConstDenseRef& G, Eigen::MatrixXd& L, Eigen::MatrixXd& Ginv) {
  if (!cholesky_lower(G, L)) return false;
  invert_lower_in_place(L);
  Ginv.setZero(G.rows(), G.rows());
  gram_tn_add(Ginv, L);  // G^-1 = L^-T L^-1
  return true;
}

bool lu_solve(DenseRef A, DenseRef X, double pivot_ratio) {
  const Eigen::Index k = A.rows();
  if (A.cols() != k || X.rows() != k) throw std::invalid_argument("lu_solve: A must be [k x k] and X [k x r]");
  const Eigen::Index r = X.cols();
  double pmax = 0.0, pmin = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < k; ++j) {
    // Pivot: the largest |A(i, j)|, i >= j; its row swapped into j in A and X.
    Eigen::Index piv = j;
    for (Eigen::Index i = j + 1; i < k; ++i)
      if (std::abs(A(i, j)) > std::abs(A(piv, j))) piv = i;
    if (piv != j) {
      A.row(j).swap(A.row(piv));
      X.row(j).swap(X.row(piv));
    }
    const double d = A(j, j);
    if (!std::isfinite(d)) return false;
    pmax = std::max(pmax, std::abs(d));
    pmin = std::min(pmin, std::abs(d));
    if (d == 0.0) return false;
    const double inv = 1.0 / d;
    for (Eigen::Index i = j + 1; i < k; ++i) A(i, j) *= inv;
    for (Eigen::Index c = j + 1; c < k; ++c) {
      const double a = A(j, c);
      if (a == 0.0) continue;
      double* col = A.col(c).data();
      const double* l = A.col(j).data();
      for (Eigen::Index i = j + 1; i < k; ++i) col[i] -= l[i] * a;
    }
    // Forward elimination of X alongside (L has a unit diagonal).
    for (Eigen::Index c = 0; c < r; ++c) {
      const double xj = X(j, c);
      if (xj == 0.0) continue;
      double* col = X.col(c).data();
      const double* l = A.col(j).data();
      for (Eigen::Index i = j + 1; i < k; ++i) col[i] -= l[i] * xj;
    }
  }
  if (k > 0 && !(pmin > pivot_ratio * pmax)) return false;
  // Back substitution with U, column by column of X (axpy form over U's columns).
  for (Eigen::Index c = 0; c < r; ++c) {
    double* x = X.col(c).data();
    for (Eigen::Index j = k - 1; j >= 0; --j) {
      x[j] /= A(j, j);
      const double xj = x[j];
      if (xj == 0.0) continue;
      const double* u = A.col(j).data();
      for (Eigen::Index i = 0; i < j; ++i) x[i] -= u[i] * xj;
    }
  }
  return true;
}

}  // namespace phd::ctrl
