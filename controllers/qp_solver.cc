// SPDX-License-Identifier: BSD-3-Clause
// Goldfarb-Idnani dual active-set method for dense strictly convex QPs.
//
// Reference: D. Goldfarb, A. Idnani, "A numerically stable dual method for solving strictly
// convex quadratic programs", Mathematical Programming 27 (1983) 1-33.
//
// Problem (see qp_solver.h):  min 1/2 x'Hx + f'x  s.t.  A_eq x = b_eq,  A_in x >= b_in.
// Every constraint is a row n_i' x (= or >=) b_i. The active set A holds q constraints with
// normals N = [n_a1 ... n_aq] (n x q) and multipliers u (q); H x + f = N u holds throughout,
// with u >= 0 on active inequalities (dual feasibility), so the method walks through dual
// feasible points and stops at the first primal feasible one, which is then optimal.
//
// Factorisation. H = L L' = U'U (Cholesky, U = L'). With Q orthogonal such that  Q' L^-1 N = [R; 0],
// R (q x q) upper triangular, we keep
//     J = L^-T Q  (n x n),   J = [J1 | J2],  J1: first q columns,  J J' = H^-1,
// so that J1' N = R and J2' N = 0. For a candidate normal n_p, with d = J' n_p = [d1; d2]:
//     z = J2 d2          primal step direction (H^-1 n_p projected on the active null space)
//     r = R^-1 d1        dual step direction (how the active multipliers change)
//     z' n_p = |d2|^2.
//
// Algorithm.
//  0. Cholesky of H (a pivot <= 0 or negligible -> NotConvex); J = L^-T = U^-1;
//     x = -H^-1 f = -J J' f; q = 0.
//  1. Equalities, in order. For each: compute d and z. If |d2| <= kDependentTol |d|, n_p is a
//     combination of the already active equality normals: the row is redundant if its residual
//     is ~0 (skipped, multiplier 0), otherwise the equalities are inconsistent -> Infeasible.
//     Otherwise take the full step t = -(n_p'x - b_p) / |d2|^2 (any sign): x += t z, add p to A.
//     Equality multipliers are free in sign and never enter a ratio test, so they are not
//     tracked; at the end they follow from stationarity projected on J_eq (J's first q_eq
//     columns): J_eq'(Hx + f - A_in' l_in) = J_eq' A_eq' l_eq = R11 l_eq.
//     From here on J_eq and R11 never change (inequalities are added and dropped behind them),
//     so step 2 only forms d[q_eq..n) = J(:, q_eq:)' n_p, r over R22 = R(q_eq:q, q_eq:q), and
//     rotates J's last n - q_eq columns.
//  2. Inequalities. s = A_in x - b_in. Among inactive rows pick the most violated one relative to
//     its row norm, s_p / |n_p| minimal with s_p < -tol_p; none -> Optimal. Candidate multiplier
//     u_p = 0. Repeat:
//       d, z, r as above (r for the active inequalities only).
//       t1 = min over active INEQUALITIES k with r_k > 0 of u_k / r_k (partial/dual step that
//            would drive u_k to zero), index l; inf if none.
//       t2 = -s_p / |d2|^2 (full step making p active), inf if |d2| <= kDependentTol |d|.
//       t1 = t2 = inf -> the dual is unbounded along [-r; 1]: Infeasible.
//       t = min(t1, t2);  x += t z (z = 0 when t2 = inf);  u += t [-r; 1].
//       t = t2 -> add p to A, back to 2.   t = t1 -> drop l from A, s_p = n_p'x - b_p, repeat.
//  The iteration cap counts active-set changes: 10*(m_eq + m_in) + 50 -> MaxIterations.
//
// Bulk start (Workspace::bulk_start, replaces step 1's sweeps when the equality rows are nonzero
// and independent): one Householder QR  L^-1 N = Q [R; 0]  of all the equality normals, J <- J Q,
// x and multipliers from R (see bulk_start). Warm start (solve(p, r, &warm)): the hinted
// inequalities are appended to N in that QR; if their multipliers are all >= 0 the point is dual
// feasible and step 2 continues from it; if it is also primal feasible it is the optimum and J is
// not even updated (the common control-loop case). Otherwise step 1 runs on the equalities alone
// and, before step 2's most-violated choice, each hinted row violated or binding at the current
// x is made active by the usual dual steps (2a). Both only reorder which violated constraint
// enters, so the optimum is unchanged; a warm solve that does not end Optimal is redone cold.
// The equalities-alone bulk start makes the same check: if no inequality is violated at the
// equality-constrained optimum, that is the optimum (all lambda_in = 0) and J is left as is.
//
// Updates of J and R (Givens rotations, O(n^2) each).
//  add p:  rotate columns (j-1, j) of J for j = n-1 .. q+1 so that d = J'n_p gets zeros in
//          d[q+1..n-1]; rotations among J2 leave J1 and R unchanged. R's new column is d[0..q].
//  drop k: delete column k of R; R is then upper Hessenberg in columns k..q-2. Rotations of rows
//          (j, j+1), j = k..q-2, restore the triangle, applied to columns (j, j+1) of J as well.
//
// Tolerances (all relative, so scaling a row or the problem does not change decisions):
//  kSymmetryTol    |H_ij - H_ji| <= 1e-9 max|H|, else InvalidInput (a non-symmetric H is a
//                  malformed problem rather than a non-convex one).
//  kPivotTol       every Cholesky pivot L_ii^2 > 1e-13 max_i H_ii, else NotConvex (a pivot
//                  <= 0: indefinite; a tiny one: singular to working precision).
//  kDependentTol   1e-10: |d2| <= 1e-10 |d| means n_p lies in the span of the active normals
//                  (|d| = |L^-1 n_p| is invariant under the rotations; its J_eq part is formed
//                  once per candidate).
//  kFeasibilityTol 1e-11: row i violated iff s_i < -1e-11 (|b_i| + |n_i| |x|).
//  kRedundantTol   1e-9: a dependent equality with |s| <= 1e-9 (|b| + |n| |x|) is redundant.
//  kVerifyTol      1e-7: final check of primal feasibility; failing it -> NumericalError.
//
// No allocation in solve() once the workspace has the problem's sizes (asserted in the tests
// by counting malloc). The solver throws nothing: bad numbers map to a status. Internal
// invariants (index ranges, active-set bookkeeping) are always-on PHD_QP_CHECKs that abort:
// they can only fail through a bug, never through the data.
//
// Cost at n = 34, m_eq = 18, m_in = 56: ~50 active-set changes; the O(n^2) Givens updates and
// the O(m_in n) slack evaluation per outer iteration dominate (see tests/bench/qp_bench.cc).
#include "controllers/qp_solver.h"

#include <algorithm>
#include <Eigen/Jacobi>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace phd::ctrl {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSymmetryTol = 1e-9;
constexpr double kPivotTol = 1e-13;
constexpr double kDependentTol = 1e-10;
constexpr double kFeasibilityTol = 1e-11;
constexpr double kRedundantTol = 1e-9;
constexpr double kVerifyTol = 1e-7;

// Always-on internal invariant (a bug, never a property of the data): report and abort.
#define PHD_QP_CHECK(cond)                                                                 \
  do {                                                                                     \
    if (!(cond)) {                                                                         \
      std::fprintf(stderr, "qp_solver.cc:%d: invariant failed: %s\n", __LINE__, #cond);    \
      std::abort();                                                                        \
    }                                                                                      \
  } while (false)

// Rotation (c, s) with [c s; -s c] [a; b] = [h; 0], h = sqrt(a^2 + b^2) > 0 (b != 0 assumed).
struct Givens {
  double c, s, h;
};
inline Givens make_givens(double a, double b) {
  const double h = std::sqrt(a * a + b * b);
  return {a / h, b / h, h};
}

// Columns a, b of M <- a c + b s, -a s + b c (Eigen's vectorised plane rotation; Eigen applies
// the transpose of the rotation it is given on the right, hence -s).
inline void rotate_columns(Eigen::MatrixXd& M, int a, int b, const Givens& g) {
  M.applyOnTheRight(a, b, Eigen::JacobiRotation<double>(g.c, -g.s));
}

// No NaN or infinity in m: x * 0 is 0 for finite x and NaN otherwise, summed without branches (Eigen's
// allFinite() tests element by element with an early exit, several times slower at these sizes).
template <class M>
bool all_finite(const M& m) {
  return m.size() == 0 || !std::isnan((m.array() * 0.0).sum());
}

std::string size_text(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + "x" + std::to_string(c);
}

}  // namespace

const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::Optimal: return "Optimal";
    case QpStatus::Infeasible: return "Infeasible";
    case QpStatus::NotConvex: return "NotConvex";
    case QpStatus::InvalidInput: return "InvalidInput";
    case QpStatus::MaxIterations: return "MaxIterations";
    case QpStatus::NumericalError: return "NumericalError";
  }
  return "Unknown";
}

struct QpSolver::Workspace {
  int n = -1, m_eq = -1, m_in = -1;
  Eigen::MatrixXd U;      // [n x n] Cholesky factor, upper triangle: H = U'U (U = L')
  Eigen::VectorXi first;  // [n] envelope: U(0:first[j], j) = 0
  Eigen::VectorXd inv_diag;  // [n] 1 / U(j, j) (multiplications instead of ~n^2 dependent divisions)
  Eigen::VectorXi jfirst;    // [n] J(0:jfirst[j], j) = 0, valid while J = U^-1 (invert_factor until J's first rotation)
  Eigen::MatrixXd J;      // [n x n] J = L^-T Q = U^-1 Q
  Eigen::MatrixXd R;      // [n x n] upper triangular; blocks R11 (equalities), R22 in use
  Eigen::MatrixXd At_eq;  // [n x m_eq] A_eq' (contiguous normals)
  Eigen::MatrixXd At_in;  // [n x m_in] A_in', formed on first use (at_in()): a tick whose optimum the
                          // bulk start finds never needs an inequality's normal as a column
  const Eigen::MatrixXd* A_in_src = nullptr;  // this solve's A_in, for at_in()
  bool at_in_ready = false;
  Eigen::VectorXd x;      // [n] current iterate
  Eigen::VectorXd d;      // [n] J' n_p
  Eigen::VectorXd r;      // [n] dual step direction, entries [q_eq, q)
  Eigen::VectorXd u;      // [n+1] inequality multipliers at [q_eq, q), the candidate's at q
  Eigen::VectorXd s_in;   // [m_in] A_in x - b_in
  Eigen::VectorXd s_eq;   // [m_eq] A_eq x - b_eq (final check)
  Eigen::VectorXd g;      // [n] H x (+ f ...) at the end
  Eigen::VectorXd norm_eq, norm_in;  // row 2-norms
  Eigen::VectorXi active;            // [n] ids: equality i -> i, inequality i -> m_eq + i
  Eigen::VectorXi in_active;         // [m_in] 1 when inequality i is in the active set
  Eigen::MatrixXd Nb, B;             // [n x n] bulk start: normals N, then L^-1 N -> [R; 0]
  Eigen::VectorXd bn, rhs, tmp, hc, z;  // [n] bulk start: |L^-1 n_k|, b_k - n_k' x, work, taus
  int q = 0;     // active constraints
  int q_eq = 0;  // of which equalities (always the first q_eq, never dropped)

  void resize(int n_, int m_eq_, int m_in_) {
    if (n_ == n && m_eq_ == m_eq && m_in_ == m_in) return;
    n = n_; m_eq = m_eq_; m_in = m_in_;
    U.resize(n, n); J.resize(n, n); R.resize(n, n); first.resize(n); inv_diag.resize(n); jfirst.resize(n);
    At_eq.resize(n, m_eq); At_in.resize(n, m_in);
    x.resize(n); d.resize(n); r.resize(n); u.resize(n + 1); g.resize(n);
    s_in.resize(m_in); s_eq.resize(m_eq); norm_eq.resize(m_eq); norm_in.resize(m_in);
    active.resize(n); in_active.resize(m_in);
    Nb.resize(n, n); B.resize(n, n); bn.resize(n); rhs.resize(n); tmp.resize(n);
    hc.resize(n); z.resize(n);
  }

  // A_in' (the inequality normals as columns), transposed on the first call of a solve.
  const Eigen::MatrixXd& at_in() {
    if (!at_in_ready) {
      At_in = A_in_src->transpose();
      at_in_ready = true;
    }
    return At_in;
  }

  // Bulk start: makes the q constraints ids[0..q) (equalities first, q_eq of them; ids as in
  // `active`) active at once from the unconstrained state (J = U^-1, x = x0, q = 0):
  //   B = J' N = L^-1 N = Q [R; 0] by Householder QR (reflectors kept in B, taus in hc),
  //   R' y = b_A - N' x0,  u = R^-1 y,  x = x0 + J Q [y; 0]   (H x + f = N u, N' x = b_A).
  // Returns 0 (nothing changed) when a column is dependent on the previous ones
  // (|R_kk| <= kDependentTol |L^-1 n_k|) or an inequality multiplier is negative (the point
  // would not be dual feasible). Otherwise the point is taken: with A_in_check != nullptr and
  // every other inequality satisfied (the violation test of step 2), it is the optimum: returns
  // 2 without updating J (u[0..q) then holds all multipliers, equalities' included; J is stale).
  // Else J <- J Q (the GI factorisation of the active set) and returns 1. One QR instead of q
  // Givens sweeps; in the warm case of an unchanged active set, no update of J at all.
  int bulk_start(const Eigen::VectorXd& b_eq, const Eigen::VectorXd& b_in, int q_new, int q_eq_new,
                 const Eigen::MatrixXd* A_in_check) {
    PHD_QP_CHECK(q == 0 && q_new <= n && q_eq_new <= q_new);
    if (q_new == 0) return 1;
    for (int k = 0; k < q_new; ++k)
      if (active[k] < m_eq) {
        Nb.col(k) = At_eq.col(active[k]);
      } else {
        Nb.col(k) = at_in().col(active[k] - m_eq);
      }
    auto Bq = B.leftCols(q_new);
    // J = U^-1 is upper triangular with J(0:jfirst[i], i) = 0, so (J' n_k)_i = J(jfirst[i]:i, i) .
    // n_k(jfirst[i]:i): plain loops (Eigen's blocked triangular product packs more than it multiplies at
    // these sizes, and knows nothing of DynWBC's block-diagonal H).
    for (int k = 0; k < q_new; ++k) {
      const double* nk = Nb.col(k).data();
      double* bk = B.col(k).data();
      for (int i = 0; i < n; ++i) {
        const double* ji = J.col(i).data();
        double dot = 0.0;
        for (int r = jfirst[i]; r <= i; ++r) dot += ji[r] * nk[r];
        bk[i] = dot;
      }
    }
    for (int k = 0; k < q_new; ++k) {
      bn[k] = Bq.col(k).norm();
      rhs[k] = (active[k] < m_eq ? b_eq[active[k]] : b_in[active[k] - m_eq]) - Nb.col(k).dot(x);
    }
    // Householder QR, column by column (contiguous dot/axpy on the trailing columns).
    for (int k = 0; k < q_new; ++k) {
      double beta = B(k, k);
      hc[k] = 0.0;
      if (k + 1 < n) {
        auto col = B.col(k).tail(n - k);
        col.makeHouseholderInPlace(hc[k], beta);
        const auto v = B.col(k).tail(n - k - 1);
        for (int j = k + 1; j < q_new && hc[k] != 0.0; ++j) {
          auto bj = B.col(j).tail(n - k);
          const double t = hc[k] * (bj[0] + v.dot(bj.tail(n - k - 1)));
          bj[0] -= t;
          bj.tail(n - k - 1) -= t * v;
        }
      }
      if (!(std::abs(beta) > kDependentTol * bn[k])) return 0;
      R.col(k).head(k) = B.col(k).head(k);
      R(k, k) = beta;
    }
    // y = R^-T rhs (forward), then u = R^-1 y (backward), both in place.
    auto Rq = R.topLeftCorner(q_new, q_new);
    Rq.triangularView<Eigen::Upper>().transpose().solveInPlace(rhs.head(q_new));
    tmp.head(q_new) = rhs.head(q_new);
    Rq.triangularView<Eigen::Upper>().solveInPlace(tmp.head(q_new));
    for (int k = q_eq_new; k < q_new; ++k)
      if (!(tmp[k] >= 0.0)) return 0;
    // z = Q [y; 0]: reflectors applied last to first.
    z.head(q_new) = rhs.head(q_new);
    z.tail(n - q_new).setZero();
    for (int k = std::min(q_new, n - 1) - 1; k >= 0; --k) {
      if (hc[k] == 0.0) continue;
      const auto v = B.col(k).tail(n - k - 1);
      auto zk = z.tail(n - k);
      const double t = hc[k] * (zk[0] + v.dot(zk.tail(n - k - 1)));
      zk[0] -= t;
      zk.tail(n - k - 1) -= t * v;
    }
    x.noalias() += J.triangularView<Eigen::Upper>() * z;
    for (int k = 0; k < q_new; ++k) {
      u[k] = tmp[k];
      if (k >= q_eq_new) in_active[active[k] - m_eq] = 1;
    }
    q = q_new;
    q_eq = q_eq_new;
    if (A_in_check != nullptr && m_in > 0) {
      s_in.noalias() = *A_in_check * x;
      s_in -= b_in;
      const double x_norm = x.norm();
      bool feasible = std::isfinite(x_norm);
      for (int i = 0; i < m_in && feasible; ++i)
        feasible = in_active[i] || norm_in[i] == 0.0 ||
                   !(s_in[i] < -kFeasibilityTol * (std::abs(b_in[i]) + norm_in[i] * x_norm));
      if (feasible) return 2;
    }
    // J <- J Q: reflectors applied on the right, first to last.
    for (int k = 0; k < std::min(q_new, n - 1); ++k) {
      if (hc[k] == 0.0) continue;
      J.rightCols(n - k).applyHouseholderOnTheRight(B.col(k).tail(n - k - 1), hc[k], tmp.data());
    }
    return 1;
  }

  // Upper Cholesky factor of H (H = U'U), column by column ("dot" form, contiguous columns):
  //   U(i, j) = (H(i, j) - U(0:i, i) . U(0:i, j)) / U(i, i)   for i < j  (times the kept reciprocal),
  //   U(j, j)^2 = H(j, j) - |U(0:j, j)|^2                     (the pivot).
  // Returns the first column whose pivot is <= pivot_floor (or NaN), else -1; `pivot_min` is the
  // smallest pivot seen. Only H's upper triangle is read. (Hand-written rather than Eigen's LLT:
  // at n ~ 34 the blocked LLT and triangular solves cost several times more.)
  //
  // Envelope: column j of U is zero above first[j], the first nonzero row of H's column j (Cholesky
  // fills nothing above it), so the dots run over [max(first[i], first[j]), i) only. Exact; it makes a
  // block-diagonal H (DynWBC's: a dense acceleration block, diagonal force weights) cost its blocks.
  int cholesky(const Eigen::MatrixXd& H, double pivot_floor, double& pivot_min) {
    pivot_min = kInf;
    for (int j = 0; j < n; ++j) {
      int f = 0;
      while (f < j && H(f, j) == 0.0) ++f;
      first[j] = f;
      U.col(j).head(f).setZero();
      double* uj = U.col(j).data();
      for (int i = f; i < j; ++i) {
        // Plain loops: the segments are short (a few entries), too short for Eigen's dot set-up.
        const double* ui = U.col(i).data();
        double dot = 0.0;
        for (int k = std::max(first[i], f); k < i; ++k) dot += ui[k] * uj[k];
        uj[i] = (H(i, j) - dot) * inv_diag[i];
      }
      double sq = 0.0;
      for (int k = f; k < j; ++k) sq += uj[k] * uj[k];
      const double pivot = H(j, j) - sq;
      pivot_min = std::min(pivot_min, pivot);
      if (!(pivot > pivot_floor)) return j;  // also catches NaN
      U(j, j) = std::sqrt(pivot);
      inv_diag[j] = 1.0 / U(j, j);
    }
    return -1;
  }

  // J = U^-1 (upper triangular). Column j solves U x = e_j bottom-up in axpy form:
  //   x_k *= 1 / U(k, k);  x(first_k:k) -= x_k U(first_k:k, k)   for k = j .. 0  (U's envelope).
  void invert_factor() {
    J.setZero();
    for (int j = 0; j < n; ++j) {
      double* x = J.col(j).data();
      x[j] = 1.0;
      int lowest = j;  // rows below it are still zero
      for (int k = j; k >= lowest; --k) {
        x[k] *= inv_diag[k];
        const double xk = x[k];
        if (xk == 0.0) continue;
        const double* uk = U.col(k).data();
        for (int i = first[k]; i < k; ++i) x[i] -= xk * uk[i];
        lowest = std::min(lowest, first[k]);
      }
      jfirst[j] = lowest;
    }
  }

  // r[q_eq, q) = R22^-1 d[q_eq, q), R22 = R(q_eq:q, q_eq:q) upper triangular, axpy form.
  void solve_r22() {
    for (int c = q - 1; c >= q_eq; --c) r[c] = d[c];
    for (int c = q - 1; c >= q_eq; --c) {
      r[c] /= R(c, c);
      if (c > q_eq) r.segment(q_eq, c - q_eq) -= r[c] * R.col(c).segment(q_eq, c - q_eq);
    }
  }

  // Appends constraint `id` whose d = J' n_p is current in d[q0..n); requires n_p independent of
  // the active normals. Rotations of columns (j-1, j), j > q, of J zero d[q+1..n); they mix only
  // J2's columns, so J1' N (= R) is unchanged. R's new column: d[q0..q].
  void add_constraint(int id, int q0) {
    PHD_QP_CHECK(q < n);
    for (int j = n - 1; j > q; --j) {
      if (d[j] == 0.0) continue;
      const Givens giv = make_givens(d[j - 1], d[j]);
      d[j - 1] = giv.h;
      d[j] = 0.0;
      rotate_columns(J, j - 1, j, giv);
    }
    R.col(q).segment(q0, q + 1 - q0) = d.segment(q0, q + 1 - q0);
    active[q] = id;
    ++q;
  }

  // Removes active-set position k (an inequality); u[k..q] shift left with it (u[q] is the
  // candidate's multiplier). Touches rows/columns >= k >= q_eq only.
  void drop_constraint(int k) {
    PHD_QP_CHECK(k >= q_eq && k < q);
    PHD_QP_CHECK(active[k] >= m_eq);
    in_active[active[k] - m_eq] = 0;
    for (int col = k; col + 1 < q; ++col) {
      R.col(col).segment(q_eq, col + 2 - q_eq) = R.col(col + 1).segment(q_eq, col + 2 - q_eq);
      active[col] = active[col + 1];
    }
    for (int i = k; i < q; ++i) u[i] = u[i + 1];
    // Restore the triangle: zero R(j+1, j) for j = k .. q-2.
    for (int j = k; j + 1 < q; ++j) {
      const double b = R(j + 1, j);
      if (b == 0.0) continue;
      const Givens giv = make_givens(R(j, j), b);
      R(j, j) = giv.h;
      R(j + 1, j) = 0.0;
      for (int col = j + 1; col + 1 < q; ++col) {
        const double a1 = R(j, col);
        const double b1 = R(j + 1, col);
        R(j, col) = giv.c * a1 + giv.s * b1;
        R(j + 1, col) = -giv.s * a1 + giv.c * b1;
      }
      rotate_columns(J, j, j + 1, giv);
    }
    --q;
  }
};

QpSolver::QpSolver() = default;
QpSolver::~QpSolver() = default;
QpSolver::QpSolver(const QpSolver&) {}
QpSolver& QpSolver::operator=(const QpSolver& other) {
  if (this != &other) ws_.reset();
  return *this;
}
QpSolver::QpSolver(QpSolver&&) noexcept = default;
QpSolver& QpSolver::operator=(QpSolver&&) noexcept = default;

QpResult QpSolver::solve(const QpProblem& problem) {
  QpResult result;
  solve(problem, result);
  return result;
}

void QpSolver::solve(const QpProblem& p, QpResult& res) { solve(p, res, nullptr); }

void QpSolver::solve(const QpProblem& p, QpResult& res, const QpWarmStart* warm) {
  res.status = QpStatus::InvalidInput;
  res.objective = 0.0;
  res.iterations = 0;
  res.active_constraints = 0;
  res.message.clear();
  res.active_set.clear();
  res.warm_started = false;

  // ---- Validation: sizes, finiteness, symmetry. ----
  const Eigen::Index n = p.H.rows();
  auto invalid = [&](std::string why) {
    res.status = QpStatus::InvalidInput;
    res.message = std::move(why);
  };
  if (n == 0) return invalid("H is empty: the problem has no variables");
  if (p.H.cols() != n) return invalid("H must be square, got " + size_text(n, p.H.cols()));
  if (p.f.size() != n)
    return invalid("f has size " + std::to_string(p.f.size()) + ", expected n = " + std::to_string(n));
  const Eigen::Index m_eq = p.b_eq.size();
  const Eigen::Index m_in = p.b_in.size();
  const bool eq_empty_ok = m_eq == 0 && p.A_eq.size() == 0;
  const bool in_empty_ok = m_in == 0 && p.A_in.size() == 0;
  if (!eq_empty_ok && (p.A_eq.rows() != m_eq || p.A_eq.cols() != n))
    return invalid("A_eq is " + size_text(p.A_eq.rows(), p.A_eq.cols()) + ", expected " +
                   size_text(m_eq, n) + " (rows = size of b_eq, columns = n)");
  if (!in_empty_ok && (p.A_in.rows() != m_in || p.A_in.cols() != n))
    return invalid("A_in is " + size_text(p.A_in.rows(), p.A_in.cols()) + ", expected " +
                   size_text(m_in, n) + " (rows = size of b_in, columns = n)");
  if (!all_finite(p.H)) return invalid("H has a non-finite entry");
  if (!all_finite(p.f)) return invalid("f has a non-finite entry");
  if (m_eq > 0 && !all_finite(p.A_eq)) return invalid("A_eq has a non-finite entry");
  if (!all_finite(p.b_eq)) return invalid("b_eq has a non-finite entry");
  if (m_in > 0 && !all_finite(p.A_in)) return invalid("A_in has a non-finite entry");
  if (!all_finite(p.b_in)) return invalid("b_in has a non-finite entry");
  {
    const double h_max = p.H.cwiseAbs().maxCoeff();
    double asym = 0.0;
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < j; ++i) asym = std::max(asym, std::abs(p.H(i, j) - p.H(j, i)));
    if (asym > kSymmetryTol * h_max)
      return invalid("H is not symmetric (max |H_ij - H_ji| = " + std::to_string(asym) + ")");
  }

  if (warm != nullptr && solve_once(p, res, warm)) {
    res.warm_started = true;
    return;
  }
  solve_once(p, res, nullptr);
}

bool QpSolver::solve_once(const QpProblem& p, QpResult& res, const QpWarmStart* warm) {
  const Eigen::Index n = p.H.rows();
  const Eigen::Index m_eq = p.b_eq.size();
  const Eigen::Index m_in = p.b_in.size();
  res.iterations = 0;
  res.active_constraints = 0;
  res.warm_started = false;
  res.message.clear();
  res.active_set.clear();
  if (res.active_set.capacity() < static_cast<std::size_t>(m_in)) res.active_set.reserve(m_in);
  if (!ws_) ws_ = std::make_unique<Workspace>();
  Workspace& w = *ws_;
  w.resize(static_cast<int>(n), static_cast<int>(m_eq), static_cast<int>(m_in));
  res.x.resize(n);
  res.lambda_eq.resize(m_eq);
  res.lambda_eq.setZero();
  res.lambda_in.resize(m_in);
  res.lambda_in.setZero();
  res.x.setZero();

  // ---- Step 0: Cholesky, J = L^-T, unconstrained minimum. ----
  {
    const double diag_max = p.H.diagonal().maxCoeff();
    double pivot_min = 0.0;
    const int bad = w.cholesky(p.H, kPivotTol * std::max(diag_max, 0.0), pivot_min);
    if (bad >= 0) {
      res.status = QpStatus::NotConvex;
      res.message = pivot_min <= 0.0
                        ? "H is not positive definite (Cholesky pivot " + std::to_string(pivot_min) +
                              " at column " + std::to_string(bad) + ")"
                        : "H is singular to working precision (Cholesky pivot " +
                              std::to_string(pivot_min) + " at column " + std::to_string(bad) + ")";
      return true;
    }
  }
  w.invert_factor();
  w.d.noalias() = w.J.transpose() * p.f;
  w.x.noalias() = w.J * w.d;
  w.x = -w.x;  // x = -H^-1 f
  w.q = 0;
  w.q_eq = 0;
  if (m_eq > 0) {
    w.At_eq = p.A_eq.transpose();
    w.norm_eq = w.At_eq.colwise().norm().transpose();
  }
  w.A_in_src = &p.A_in;
  w.at_in_ready = false;
  if (m_in > 0) {  // row norms, accumulated over A_in's contiguous columns
    w.norm_in.setZero();
    for (Eigen::Index j = 0; j < n; ++j) w.norm_in += p.A_in.col(j).cwiseAbs2();
    w.norm_in = w.norm_in.cwiseSqrt();
  }
  w.in_active.setZero();
  const int max_iterations = static_cast<int>(10 * (m_eq + m_in) + 50);
  auto finish = [&](QpStatus status, const char* why) {
    res.status = status;
    res.message = why;
    res.x = w.x;
  };

  // Zero rows: 0 = b / 0 >= b hold or fail regardless of x.
  for (Eigen::Index i = 0; i < m_eq; ++i)
    if (w.norm_eq[i] == 0.0 && p.b_eq[i] != 0.0)
      return finish(QpStatus::Infeasible, "an equality row of A_eq is zero but its b_eq is not"), true;
  for (Eigen::Index i = 0; i < m_in; ++i)
    if (w.norm_in[i] == 0.0 && p.b_in[i] > 0.0)
      return finish(QpStatus::Infeasible, "an inequality row of A_in is zero and its b_in > 0"), true;

  // ---- Step 1: equalities (full steps; their multipliers are recovered at the end). First all
  // at once (with the warm hints, when given: bulk_start), else one by one, which also handles
  // redundant and inconsistent equalities. ----
  bool hints_done = false;    // the warm hints were taken by bulk_start
  bool bulk_optimal = false;  // ... and its point is the optimum (J not updated)
  {
    int qb = 0;
    for (int i = 0; i < m_eq; ++i)
      if (w.norm_eq[i] != 0.0 && qb < n) w.active[qb++] = i;
    const int qb_eq = qb;
    bool eq_fits = qb_eq == m_eq;  // no zero rows skipped and not more rows than n
    for (int i = 0; i < m_eq && eq_fits; ++i) eq_fits = w.norm_eq[i] != 0.0;
    if (eq_fits && warm != nullptr) {
      for (const int ip : warm->active_in) {
        if (qb >= n) break;
        if (ip < 0 || ip >= m_in || w.in_active[ip] || w.norm_in[ip] == 0.0) continue;
        w.in_active[ip] = 1;  // marks duplicates; reset below
        w.active[qb++] = static_cast<int>(m_eq) + ip;
      }
      for (int k = qb_eq; k < qb; ++k) w.in_active[w.active[k] - m_eq] = 0;
      if (qb > qb_eq) {
        const int got = w.bulk_start(p.b_eq, p.b_in, qb, qb_eq, &p.A_in);
        hints_done = got > 0;
        bulk_optimal = got == 2;
        if (hints_done) res.iterations += qb;
      }
    }
    // Equalities alone; when no inequality is violated at their optimum, that is the optimum (and J
    // is not updated), the common case of a tick whose constraints are all inactive.
    if (!hints_done && eq_fits) {
      const int got = w.bulk_start(p.b_eq, p.b_in, qb_eq, qb_eq, &p.A_in);
      if (got > 0) res.iterations += qb_eq;
      bulk_optimal = got == 2;
    }
  }
  for (int i = (w.q > 0 ? static_cast<int>(m_eq) : 0); i < m_eq; ++i) {
    if (w.norm_eq[i] == 0.0) continue;  // 0 = 0
    const auto n_p = w.At_eq.col(i);
    const double s_p = n_p.dot(w.x) - p.b_eq[i];
    const int m = static_cast<int>(n) - w.q;
    w.d.noalias() = w.J.transpose() * n_p;
    const double d2_norm2 = m > 0 ? w.d.tail(m).squaredNorm() : 0.0;
    if (!(std::sqrt(d2_norm2) > kDependentTol * w.d.norm())) {
      const double scale = std::abs(p.b_eq[i]) + w.norm_eq[i] * w.x.norm();
      if (std::abs(s_p) <= kRedundantTol * scale) continue;  // redundant, multiplier 0
      return finish(QpStatus::Infeasible,
                    "the equality constraints are linearly dependent and inconsistent"), true;
    }
    const double t = -s_p / d2_norm2;
    w.x.noalias() += w.J.rightCols(m) * (t * w.d.tail(m));  // x += t z, z = J2 d2
    w.add_constraint(i, 0);
    ++res.iterations;
  }
  if (!hints_done) w.q_eq = w.q;
  const int q_eq = w.q_eq;
  const int live = static_cast<int>(n) - q_eq;  // J's columns that inequalities can change

  // ---- Step 2: inequalities. J's first q_eq columns and R11 stay fixed from here on, so
  // d, r and the rotations only involve columns/rows >= q_eq. ----
  // One dual step sequence making inequality ip active (adding it, possibly after partial steps
  // that drop others). s_p = its slack at the current x. With skip_if_dependent (warm hints that
  // are only binding, not violated) a candidate dependent on the active normals is left out
  // before anything changes. Returns 0 added, 1 skipped, 2 failed (finish() called).
  auto make_active = [&](int ip, double s_p, bool skip_if_dependent) -> int {
    const auto n_p = w.at_in().col(ip);
    // |J' n_p| = |L^-1 n_p| is invariant under the rotations; its fixed part J_eq' n_p once.
    double d_eq_norm2 = 0.0;
    if (q_eq > 0) {
      w.d.head(q_eq).noalias() = w.J.leftCols(q_eq).transpose() * n_p;
      d_eq_norm2 = w.d.head(q_eq).squaredNorm();
    }
    w.u[w.q] = 0.0;
    bool first = true;
    while (true) {
      if (res.iterations >= max_iterations) {
        finish(QpStatus::MaxIterations, "iteration cap 10*(m_eq+m_in)+50 reached");
        return 2;
      }
      const int m = static_cast<int>(n) - w.q;
      const int qi = w.q - q_eq;  // active inequalities
      w.d.tail(live).noalias() = w.J.rightCols(live).transpose() * n_p;
      const double d2_norm2 = m > 0 ? w.d.tail(m).squaredNorm() : 0.0;
      const double d_norm = std::sqrt(d_eq_norm2 + w.d.tail(live).squaredNorm());
      const bool dependent = !(std::sqrt(d2_norm2) > kDependentTol * d_norm);
      if (first && dependent && skip_if_dependent) return 1;
      first = false;
      w.solve_r22();
      // Full step: s_p < 0 in exact arithmetic; rounding after partial steps may leave it ~0.
      const double t2 = dependent ? kInf : std::max(0.0, -s_p / d2_norm2);
      double t1 = kInf;
      int l = -1;
      for (int k = q_eq; k < w.q; ++k) {
        if (w.r[k] > 0.0) {
          const double ratio = std::max(w.u[k], 0.0) / w.r[k];
          if (ratio < t1) {
            t1 = ratio;
            l = k;
          }
        }
      }
      if (std::isnan(t2) || std::isnan(t1)) {
        finish(QpStatus::NumericalError, "non-finite step length");
        return 2;
      }
      if (t1 == kInf && t2 == kInf) {
        finish(QpStatus::Infeasible, "the inequality constraints cannot be satisfied "
                                     "(together with the equalities)");
        return 2;
      }
      const double t = std::min(t1, t2);
      if (t2 < kInf && m > 0) w.x.noalias() += w.J.rightCols(m) * (t * w.d.tail(m));
      w.u.segment(q_eq, qi) -= t * w.r.segment(q_eq, qi);
      w.u[w.q] += t;
      ++res.iterations;
      if (t2 <= t1) {
        w.in_active[ip] = 1;
        w.add_constraint(static_cast<int>(m_eq) + ip, q_eq);
        return 0;
      }
      w.u[l] = 0.0;
      w.drop_constraint(l);
      s_p = n_p.dot(w.x) - p.b_in[ip];
    }
  };

  // 2a. Warm start: the hinted rows, in order, each made active when it is violated or binding
  // at the current iterate (a strictly satisfied row cannot be added: its multiplier would have
  // to be negative). Any choice of violated candidate is a valid dual step, so this changes the
  // path, not the optimum; 2b then continues from wherever the hints left the iterate.
  if (warm != nullptr && m_in > 0 && !hints_done && !bulk_optimal) {
    for (const int ip : warm->active_in) {
      if (ip < 0 || ip >= m_in || w.in_active[ip] || w.norm_in[ip] == 0.0) continue;
      const double s_p = w.at_in().col(ip).dot(w.x) - p.b_in[ip];
      const double tol = kFeasibilityTol * (std::abs(p.b_in[ip]) + w.norm_in[ip] * w.x.norm());
      if (!(s_p <= tol)) continue;  // strictly satisfied (or NaN: left to 2b's checks)
      if (make_active(ip, s_p, /*skip_if_dependent=*/s_p >= -tol) == 2) return false;
    }
  }

  // 2b. Most violated row first, until none is violated.
  while (m_in > 0 && !bulk_optimal) {
    w.s_in.noalias() = p.A_in * w.x;
    w.s_in -= p.b_in;
    const double x_norm = w.x.norm();
    if (!std::isfinite(x_norm)) {
      finish(QpStatus::NumericalError, "the iterate became non-finite");
      return warm == nullptr;
    }
    int ip = -1;
    double worst = 0.0;
    for (int i = 0; i < m_in; ++i) {
      if (w.in_active[i] || w.norm_in[i] == 0.0) continue;
      const double s = w.s_in[i];
      if (!(s < -kFeasibilityTol * (std::abs(p.b_in[i]) + w.norm_in[i] * x_norm))) continue;
      const double v = -s / w.norm_in[i];
      if (v > worst) {
        worst = v;
        ip = i;
      }
    }
    if (ip < 0) break;  // primal feasible: optimal
    if (make_active(ip, w.s_in[ip], false) == 2) return warm == nullptr;
  }

  // ---- Output. Inequality multipliers from u; equality ones from stationarity restricted to
  // J_eq: J_eq'(Hx + f - A_in' l_in) = J_eq' A_eq' l_eq = R11 l_eq. ----
  res.x = w.x;
  for (int k = q_eq; k < w.q; ++k) {
    const int id = w.active[k] - static_cast<int>(m_eq);
    PHD_QP_CHECK(id >= 0 && id < m_in && w.in_active[id] == 1);
    res.lambda_in[id] = std::max(w.u[k], 0.0);
    res.active_set.push_back(id);
    ++res.active_constraints;
  }
  w.g.noalias() = p.H * w.x;
  res.objective = 0.5 * w.x.dot(w.g) + p.f.dot(w.x);
  if (q_eq > 0 && bulk_optimal) {
    for (int k = 0; k < q_eq; ++k) res.lambda_eq[w.active[k]] = w.u[k];
  } else if (q_eq > 0) {
    w.g += p.f;
    if (m_in > 0) w.g.noalias() -= p.A_in.transpose() * res.lambda_in;
    w.r.head(q_eq).noalias() = w.J.leftCols(q_eq).transpose() * w.g;
    w.R.topLeftCorner(q_eq, q_eq).triangularView<Eigen::Upper>().solveInPlace(w.r.head(q_eq));
    for (int k = 0; k < q_eq; ++k) {
      PHD_QP_CHECK(w.active[k] >= 0 && w.active[k] < m_eq);
      res.lambda_eq[w.active[k]] = w.r[k];
    }
  }

  // ---- Final check of primal feasibility (guards against loss of accuracy). ----
  const double x_norm = w.x.norm();
  bool ok = std::isfinite(res.objective) && std::isfinite(x_norm);
  if (m_eq > 0) {
    w.s_eq.noalias() = p.A_eq * w.x;
    w.s_eq -= p.b_eq;
    for (Eigen::Index i = 0; i < m_eq && ok; ++i)
      ok = std::abs(w.s_eq[i]) <= kVerifyTol * (std::abs(p.b_eq[i]) + w.norm_eq[i] * x_norm);
  }
  if (m_in > 0) {
    if (!bulk_optimal) {  // (the bulk start's optimum left s_in = A_in x - b_in at this very x)
      w.s_in.noalias() = p.A_in * w.x;
      w.s_in -= p.b_in;
    }
    for (Eigen::Index i = 0; i < m_in && ok; ++i)
      ok = w.s_in[i] >= -kVerifyTol * (std::abs(p.b_in[i]) + w.norm_in[i] * x_norm);
  }
  if (!ok) {
    res.status = QpStatus::NumericalError;
    res.message = "final check failed: the iterate violates the constraints (ill-conditioned data)";
    return warm == nullptr;
  }
  res.status = QpStatus::Optimal;
  return true;
}

}  // namespace phd::ctrl
