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

}  // namespace

namespace {

// c[0..m) += sum_p a_p[0..m) * b_p over k columns of A (outer stride lda), four at a time so that c is
// loaded and stored once per four columns; b(p) gives the scalar of column p.
template <class Scalar>
inline void axpy_columns(double* __restrict c, const double* __restrict a, Eigen::Index lda, Eigen::Index m,
                         Eigen::Index k, Scalar b) {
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
    for (Eigen::Index i = 0; i < m; ++i) {
      const double* a = A.col(i).data();
      double dot = 0.0;
      for (Eigen::Index p = 0; p < k; ++p) dot += a[p] * b[p];
      c[i] += alpha * dot;
    }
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
      const double* a = A.col(i).data();
      double dot = 0.0;
      for (Eigen::Index p = 0; p < k; ++p) dot += a[p] * b[p];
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

bool cholesky_upper(const ConstDenseRef& G, Eigen::MatrixXd& U) {
  const Eigen::Index k = G.rows();
  if (G.cols() != k) throw std::invalid_argument("cholesky_upper: G must be square");
  U.resize(k, k);
  // Column by column: U(i, j) = (G(i, j) - U(0:i, i) . U(0:i, j)) / U(i, i),
  // U(j, j)^2 = G(j, j) - |U(0:j, j)|^2. The divisions, a chain along each column, become
  // multiplications by kept reciprocals (on the stack up to k = 64).
  constexpr Eigen::Index kMax = 64;
  double inv_stack[kMax];
  for (Eigen::Index j = 0; j < k; ++j) {
    double* uj = U.col(j).data();
    for (Eigen::Index i = 0; i < j; ++i) {
      const double* ui = U.col(i).data();
      double dot = 0.0;
      for (Eigen::Index p = 0; p < i; ++p) dot += ui[p] * uj[p];
      uj[i] = k <= kMax ? (G(i, j) - dot) * inv_stack[i] : (G(i, j) - dot) / ui[i];
    }
    double sq = 0.0;
    for (Eigen::Index p = 0; p < j; ++p) sq += uj[p] * uj[p];
    const double pivot = G(j, j) - sq;
    if (!(pivot > 0.0) || !std::isfinite(pivot)) return false;
    uj[j] = std::sqrt(pivot);
    if (k <= kMax) inv_stack[j] = 1.0 / uj[j];
    for (Eigen::Index i = j + 1; i < k; ++i) uj[i] = 0.0;
  }
  return true;
}

void invert_upper_in_place(Eigen::MatrixXd& U) {
  const Eigen::Index k = U.rows();
  // Column j of U^-1 is y with U y = e_j: y_j = 1 / U(j, j), y(0:j) = -U^-1(0:j, 0:j) U(0:j, j) y_j,
  // using the columns 0..j-1 already inverted; entry i reads the old U(i:j, j) only, so increasing i
  // can overwrite in place.
  for (Eigen::Index j = 0; j < k; ++j) {
    double* x = U.col(j).data();
    const double yj = 1.0 / x[j];
    for (Eigen::Index i = 0; i < j; ++i) {
      double s = 0.0;
      for (Eigen::Index p = i; p < j; ++p) s += U(i, p) * x[p];
      x[i] = -s * yj;
    }
    x[j] = yj;
  }
}

void upper_times_transpose(const Eigen::MatrixXd& V, Eigen::MatrixXd& out) {
  const Eigen::Index k = V.rows();
  out.resize(k, k);
  // (V V')(i, j) = V(i, j:k) . V(j, j:k) for i <= j (V upper triangular).
  for (Eigen::Index j = 0; j < k; ++j) {
    for (Eigen::Index i = 0; i <= j; ++i) {
      double s = 0.0;
      for (Eigen::Index p = j; p < k; ++p) s += V(i, p) * V(j, p);
      out(i, j) = s;
      out(j, i) = s;
    }
  }
}

bool spd_inverse(const ConstDenseRef& G, Eigen::MatrixXd& U, Eigen::MatrixXd& Ginv) {
  if (!cholesky_upper(G, U)) return false;
  invert_upper_in_place(U);
  upper_times_transpose(U, Ginv);  // G^-1 = U^-1 U^-T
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

void solve_ut(const Eigen::MatrixXd& U, DenseRef X) {
  const Eigen::Index k = U.rows();
  if (U.cols() != k || X.rows() != k) throw std::invalid_argument("solve_ut: U must be [k x k] and X [k x r]");
  constexpr Eigen::Index kMax = 64;  // reciprocal diagonal on the stack (the divisions chain otherwise)
  double inv[kMax];
  const bool kept = k <= kMax;
  for (Eigen::Index i = 0; kept && i < k; ++i) inv[i] = 1.0 / U(i, i);
  // U' x = b, row i: sum_{p <= i} U(p, i) x_p = b_i (U's column i, contiguous).
  for (Eigen::Index c = 0; c < X.cols(); ++c) {
    double* x = X.col(c).data();
    for (Eigen::Index i = 0; i < k; ++i) {
      const double* u = U.col(i).data();
      double s = x[i];
      for (Eigen::Index p = 0; p < i; ++p) s -= u[p] * x[p];
      x[i] = kept ? s * inv[i] : s / u[i];
    }
  }
}

}  // namespace phd::ctrl
