// SPDX-License-Identifier: BSD-3-Clause
// Tests of the Goldfarb-Idnani QP solver (controllers/qp_solver.h):
//  - hand-checked problems with closed-form optima;
//  - random feasible problems of the whole-body controller's size, against ALGLIB's dense IPM,
//    plus the KKT conditions of our solution;
//  - infeasible, non-convex and invalid problems;
//  - degenerate constraint sets (redundant equalities, duplicated inequalities, zero rows);
//  - no heap allocation when re-solving a problem of the same size.
#include "controllers/qp_solver.h"

#include "controllers/dyn_wbc.h"

#include <gtest/gtest.h>
#include <optimization.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

// ---- Allocation counting (glibc): every malloc-family call in the process goes through here.
// Eigen allocates with std::malloc and libstdc++'s operator new calls malloc, so this sees both.
#if defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
}
namespace {
std::atomic<long> g_allocations{0};
}
extern "C" {
void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(ptr, size);
}
void free(void* ptr) { __libc_free(ptr); }
}
// For the other tests of this binary (wbc_controller_test.cc).
long phd_test_allocation_count() { return g_allocations.load(std::memory_order_relaxed); }
#define PHD_COUNTS_ALLOCATIONS 1
#endif

namespace phd::ctrl {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// ---------------------------------------------------------------------------------------------
// Helpers

// Sizes of a random problem.
struct Dims {
  int n, m_eq, m_in;
  bool sparse_H = false;  // H with zero entries (block-diagonal, maybe permuted)
};

// Random strictly convex problem, feasible by construction: a point x0 satisfies
// A_eq x0 = b_eq and A_in x0 - b_in = slack >= 0 (30% of the slacks are exactly 0).
QpProblem random_feasible(std::mt19937_64& rng, const Dims& dims) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const int n = dims.n;
  auto gauss = [&](int r, int c) {
    MatrixXd m(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) m(i, j) = g(rng);
    return m;
  };
  QpProblem p;
  const MatrixXd M = gauss(n, n);
  p.H = M * M.transpose() / n + 0.1 * MatrixXd::Identity(n, n);  // eigenvalues in ~[0.1, 4.1]
  if (dims.sparse_H) {
    // Block-diagonal (random block sizes 1-8, like DynWBC's dense acceleration block and diagonal
    // force weights), symmetrically permuted half of the time: columns with varied leading zeros.
    p.H.setZero();
    for (int b0 = 0; b0 < n;) {
      const int size = std::min(n - b0, std::uniform_int_distribution<int>(1, 8)(rng));
      const MatrixXd B = gauss(size, size);
      p.H.block(b0, b0, size, size) = B * B.transpose() / size + 0.1 * MatrixXd::Identity(size, size);
      b0 += size;
    }
    if (uni(rng) < 0.5) {
      Eigen::PermutationMatrix<Eigen::Dynamic> perm(n);
      perm.setIdentity();
      std::shuffle(perm.indices().data(), perm.indices().data() + n, rng);
      p.H = perm * p.H * perm.transpose();
    }
  }
  p.f = 3.0 * gauss(n, 1);
  const VectorXd x0 = gauss(n, 1);
  p.A_eq = gauss(dims.m_eq, n);
  p.b_eq = p.A_eq * x0;
  p.A_in = gauss(dims.m_in, n);
  VectorXd slack(dims.m_in);
  for (int i = 0; i < dims.m_in; ++i) slack[i] = uni(rng) < 0.3 ? 0.0 : uni(rng);
  p.b_in = p.A_in * x0 - slack;
  return p;
}

// Reference solution by ALGLIB's dense interior-point QP solver with tight stopping criteria.
struct Reference {
  VectorXd x;
  int termination = 0;
};
Reference alglib_solve(const QpProblem& p) {
  const int n = static_cast<int>(p.H.rows());
  const int m_eq = static_cast<int>(p.b_eq.size());
  const int m_in = static_cast<int>(p.b_in.size());
  alglib::minqpstate state;
  alglib::minqpreport report;
  alglib::minqpcreate(n, state);
  alglib::real_2d_array a;
  a.setlength(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = p.H(i, j);
  alglib::minqpsetquadraticterm(state, a, true);
  alglib::real_1d_array b, scale;
  b.setlength(n);
  scale.setlength(n);
  for (int i = 0; i < n; ++i) {
    b[i] = p.f[i];
    scale[i] = 1.0;
  }
  alglib::minqpsetlinearterm(state, b);
  alglib::minqpsetscale(state, scale);
  const int k = m_eq + m_in;
  if (k > 0) {
    alglib::real_2d_array c;
    alglib::real_1d_array lo, hi;
    c.setlength(k, n);
    lo.setlength(k);
    hi.setlength(k);
    for (int i = 0; i < k; ++i) {
      const bool eq = i < m_eq;
      for (int j = 0; j < n; ++j) c(i, j) = eq ? p.A_eq(i, j) : p.A_in(i - m_eq, j);
      lo[i] = eq ? p.b_eq[i] : p.b_in[i - m_eq];
      hi[i] = eq ? p.b_eq[i] : alglib::fp_posinf;
    }
    alglib::minqpsetlc2dense(state, c, lo, hi, k);
  }
  alglib::minqpsetalgodenseipm(state, 1e-12);
  alglib::minqpoptimize(state);
  alglib::real_1d_array x;
  alglib::minqpresults(state, x, report);
  Reference ref;
  ref.x.resize(n);
  for (int i = 0; i < n; ++i) ref.x[i] = x[i];
  ref.termination = static_cast<int>(report.terminationtype);
  return ref;
}

double objective(const QpProblem& p, const VectorXd& x) { return 0.5 * x.dot(p.H * x) + p.f.dot(x); }

// KKT residuals of (x, lambda_eq, lambda_in), each relative to the size of its terms.
struct Kkt {
  double stationarity = 0;     // |Hx + f - A_eq' l_eq - A_in' l_in|_inf / scale
  double equality = 0;         // max_i |A_eq x - b_eq|_i / (|b_i| + |a_i|_1 |x|_inf + 1)
  double inequality = 0;       // max_i max(0, b_i - a_i x) / (|b_i| + |a_i|_1 |x|_inf + 1)
  double complementarity = 0;  // max_i l_i |s_i| / (scale_i (1 + |l|_inf))
  double dual = 0;             // max_i max(0, -l_i)
};
Kkt kkt(const QpProblem& p, const QpResult& r) {
  Kkt k;
  const VectorXd& x = r.x;
  const double xn = x.lpNorm<Eigen::Infinity>();
  VectorXd g = p.H * x + p.f;
  double scale = p.H.lpNorm<Eigen::Infinity>() * xn + p.f.lpNorm<Eigen::Infinity>() + 1.0;
  if (p.b_eq.size() > 0) {
    g -= p.A_eq.transpose() * r.lambda_eq;
    scale += p.A_eq.lpNorm<Eigen::Infinity>() * r.lambda_eq.lpNorm<1>();
  }
  if (p.b_in.size() > 0) {
    g -= p.A_in.transpose() * r.lambda_in;
    scale += p.A_in.lpNorm<Eigen::Infinity>() * r.lambda_in.lpNorm<1>();
  }
  k.stationarity = g.lpNorm<Eigen::Infinity>() / scale;
  for (int i = 0; i < p.b_eq.size(); ++i) {
    const double s = p.A_eq.row(i).dot(x) - p.b_eq[i];
    const double si = std::abs(p.b_eq[i]) + p.A_eq.row(i).lpNorm<1>() * xn + 1.0;
    k.equality = std::max(k.equality, std::abs(s) / si);
  }
  const double lmax = 1.0 + (p.b_in.size() > 0 ? r.lambda_in.lpNorm<Eigen::Infinity>() : 0.0);
  for (int i = 0; i < p.b_in.size(); ++i) {
    const double s = p.A_in.row(i).dot(x) - p.b_in[i];
    const double si = std::abs(p.b_in[i]) + p.A_in.row(i).lpNorm<1>() * xn + 1.0;
    k.inequality = std::max(k.inequality, std::max(0.0, -s) / si);
    k.complementarity = std::max(k.complementarity, r.lambda_in[i] * std::abs(s) / (si * lmax));
    k.dual = std::max(k.dual, -r.lambda_in[i]);
  }
  return k;
}

void expect_kkt(const QpProblem& p, const QpResult& r, double tol, const std::string& what) {
  ASSERT_EQ(r.lambda_eq.size(), p.b_eq.size()) << what;
  ASSERT_EQ(r.lambda_in.size(), p.b_in.size()) << what;
  const Kkt k = kkt(p, r);
  EXPECT_LE(k.stationarity, tol) << what;
  EXPECT_LE(k.equality, tol) << what;
  EXPECT_LE(k.inequality, tol) << what;
  EXPECT_LE(k.complementarity, tol) << what;
  EXPECT_LE(k.dual, 0.0) << what;  // multipliers are returned clamped to >= 0
}

QpProblem box_problem() {
  // min 1/2 |x|^2 - c'x  s.t.  lo <= x <= hi : x = clamp(c, lo, hi).
  QpProblem p;
  const int n = 5;
  p.H = MatrixXd::Identity(n, n);
  VectorXd c(n), lo(n), hi(n);
  c << -3.0, 0.5, 2.0, 7.0, -0.25;
  lo << -1.0, -1.0, -1.0, -1.0, 0.0;
  hi << 1.0, 1.0, 3.0, 4.0, 1.0;
  p.f = -c;
  p.A_in.resize(2 * n, n);
  p.A_in << MatrixXd::Identity(n, n), -MatrixXd::Identity(n, n);
  p.b_in.resize(2 * n);
  p.b_in << lo, -hi;
  return p;
}

// ---------------------------------------------------------------------------------------------
// Hand-checked problems

TEST(QpSolverTest, UnconstrainedMinimum) {
  QpProblem p;
  p.H = Eigen::Vector2d(2.0, 4.0).asDiagonal();
  p.f = Eigen::Vector2d(-2.0, -4.0);
  QpSolver solver;
  const QpResult r = solver.solve(p);
  ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-14);
  EXPECT_NEAR(r.x[1], 1.0, 1e-14);
  EXPECT_NEAR(r.objective, -3.0, 1e-14);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.active_constraints, 0);
}

TEST(QpSolverTest, OneActiveInequality) {
  // min 1/2|x|^2 s.t. x0 + x1 >= 2 (active, multiplier 1), x0 >= -5 (inactive).
  QpProblem p;
  p.H = MatrixXd::Identity(2, 2);
  p.f = VectorXd::Zero(2);
  p.A_in.resize(2, 2);
  p.A_in << 1.0, 1.0, 1.0, 0.0;
  p.b_in = Eigen::Vector2d(2.0, -5.0);
  const QpResult r = QpSolver().solve(p);
  ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-14);
  EXPECT_NEAR(r.x[1], 1.0, 1e-14);
  EXPECT_NEAR(r.objective, 1.0, 1e-14);
  EXPECT_NEAR(r.lambda_in[0], 1.0, 1e-14);
  EXPECT_EQ(r.lambda_in[1], 0.0);
  EXPECT_EQ(r.active_constraints, 1);
  EXPECT_EQ(r.iterations, 1);
}

TEST(QpSolverTest, EqualityOnly) {
  // min 1/2|x|^2 + x2 s.t. x0 + x1 + x2 = 3:  x = (4/3, 4/3, 1/3), lambda = 4/3.
  QpProblem p;
  p.H = MatrixXd::Identity(3, 3);
  p.f = Eigen::Vector3d(0.0, 0.0, 1.0);
  p.A_eq = Eigen::RowVector3d(1.0, 1.0, 1.0);
  p.b_eq = VectorXd::Constant(1, 3.0);
  const QpResult r = QpSolver().solve(p);
  ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
  EXPECT_NEAR(r.x[0], 4.0 / 3.0, 1e-14);
  EXPECT_NEAR(r.x[1], 4.0 / 3.0, 1e-14);
  EXPECT_NEAR(r.x[2], 1.0 / 3.0, 1e-14);
  EXPECT_NEAR(r.lambda_eq[0], 4.0 / 3.0, 1e-14);
  EXPECT_EQ(r.active_constraints, 0);
}

TEST(QpSolverTest, EqualityAndInequality) {
  // min 1/2|x|^2 s.t. x0 + x1 = 2, x0 >= 1.5: x = (1.5, 0.5), l_eq = 0.5, l_in = 1.
  QpProblem p;
  p.H = MatrixXd::Identity(2, 2);
  p.f = VectorXd::Zero(2);
  p.A_eq = Eigen::RowVector2d(1.0, 1.0);
  p.b_eq = VectorXd::Constant(1, 2.0);
  p.A_in = Eigen::RowVector2d(1.0, 0.0);
  p.b_in = VectorXd::Constant(1, 1.5);
  const QpResult r = QpSolver().solve(p);
  ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
  EXPECT_NEAR(r.x[0], 1.5, 1e-14);
  EXPECT_NEAR(r.x[1], 0.5, 1e-14);
  EXPECT_NEAR(r.lambda_eq[0], 0.5, 1e-14);
  EXPECT_NEAR(r.lambda_in[0], 1.0, 1e-14);
}

TEST(QpSolverTest, BoxConstraintsClamp) {
  const QpProblem p = box_problem();
  const QpResult r = QpSolver().solve(p);
  ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
  VectorXd expected(5);
  expected << -1.0, 0.5, 2.0, 4.0, 0.0;
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(r.x[i], expected[i], 1e-14) << i;
  EXPECT_EQ(r.active_constraints, 3);  // x0 >= -1, x3 <= 4, x4 >= 0
  EXPECT_NEAR(r.lambda_in[0], 2.0, 1e-14);   // x0 >= -1: c0 - x0 = -2 -> multiplier 2
  EXPECT_NEAR(r.lambda_in[8], 3.0, 1e-14);   // -x3 >= -4: multiplier 3
  EXPECT_NEAR(r.lambda_in[4], 0.25, 1e-14);  // x4 >= 0: multiplier 0.25
  expect_kkt(p, r, 1e-14, "box");
}

TEST(QpSolverTest, TwoActiveInequalities) {
  // Projection of (2, 2) onto {x0 <= 1, x0 + x1 <= 2.5, x1 <= 1.8}: x = (1, 1.5).
  // The most violated row x0 + x1 <= 2.5 (1.5/sqrt2 ~ 1.06) enters first -> (1.25, 1.25), then
  // x0 <= 1 -> (1, 1.5); x1 <= 1.8 is never violated. Hx + f = (-1, -0.5) = A_in' l:
  // l = (0.5, 0.5, 0).
  QpProblem p;
  p.H = MatrixXd::Identity(2, 2);
  p.f = Eigen::Vector2d(-2.0, -2.0);
  p.A_in.resize(3, 2);
  p.A_in << -1.0, 0.0, -1.0, -1.0, 0.0, -1.0;
  p.b_in = Eigen::Vector3d(-1.0, -2.5, -1.8);
  const QpResult r = QpSolver().solve(p);
  ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-14);
  EXPECT_NEAR(r.x[1], 1.5, 1e-14);
  EXPECT_NEAR(r.lambda_in[0], 0.5, 1e-14);
  EXPECT_NEAR(r.lambda_in[1], 0.5, 1e-14);
  EXPECT_EQ(r.lambda_in[2], 0.0);
  EXPECT_EQ(r.iterations, 2);
  expect_kkt(p, r, 1e-14, "two active");
}

TEST(QpSolverTest, PartialStepDropsAConstraint) {
  // min 50 x0^2 + 1/2 x1^2 s.t. x1 >= 1 (c1), x0 + x1 >= 1.3 (c2). At the origin c1 is the most
  // violated (1 > 1.3/sqrt2) and enters: x = (0, 1). c2 is then violated; in the H metric its
  // projection alone, x = (1.3/101, 130/101), satisfies c1 strictly, so the dual step must drive
  // c1's multiplier to 0 and drop it (add, drop, add). l2 = 130/101.
  QpProblem p;
  p.H = Eigen::Vector2d(100.0, 1.0).asDiagonal();
  p.f = VectorXd::Zero(2);
  p.A_in.resize(2, 2);
  p.A_in << 0.0, 1.0, 1.0, 1.0;
  p.b_in = Eigen::Vector2d(1.0, 1.3);
  const QpResult r = QpSolver().solve(p);
  ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
  EXPECT_NEAR(r.x[0], 1.3 / 101.0, 1e-14);
  EXPECT_NEAR(r.x[1], 130.0 / 101.0, 1e-14);
  EXPECT_EQ(r.lambda_in[0], 0.0);
  EXPECT_NEAR(r.lambda_in[1], 130.0 / 101.0, 1e-14);
  EXPECT_EQ(r.active_constraints, 1);
  EXPECT_EQ(r.iterations, 3);
  expect_kkt(p, r, 1e-14, "partial step");
}

// ---------------------------------------------------------------------------------------------
// Random feasible problems against ALGLIB

TEST(QpSolverTest, RandomFeasibleMatchesAlglib) {
  std::mt19937_64 rng(20261212);
  QpSolver solver;
  QpResult r;
  int compared = 0, alglib_failures = 0, with_active = 0;
  double worst_dx = 0.0, worst_kkt = 0.0;
  constexpr int kProblems = 1000;
  for (int trial = 0; trial < kProblems; ++trial) {
    Dims dims{34, 18, 56};  // the whole-body controller's size, every other problem
    if (trial % 2 == 1) {
      const int n = std::uniform_int_distribution<int>(12, 40)(rng);
      dims = {n, std::uniform_int_distribution<int>(0, std::min(28, n - 2))(rng),
              std::uniform_int_distribution<int>(40, 60)(rng)};
    }
    dims.sparse_H = trial % 4 >= 2;  // half the problems: an H with an envelope (Cholesky skips zeros)
    const QpProblem p = random_feasible(rng, dims);
    const std::string what = "trial " + std::to_string(trial) + " n=" + std::to_string(dims.n) +
                             " m_eq=" + std::to_string(dims.m_eq) + " m_in=" + std::to_string(dims.m_in);
    solver.solve(p, r);
    ASSERT_EQ(r.status, QpStatus::Optimal) << what << ": " << r.message;
    ASSERT_LE(r.iterations, 10 * (dims.m_eq + dims.m_in) + 50);
    if (r.active_constraints > 0) ++with_active;
    const Kkt k = kkt(p, r);
    worst_kkt = std::max({worst_kkt, k.stationarity, k.equality, k.inequality, k.complementarity});
    expect_kkt(p, r, 1e-10, what);

    const Reference ref = alglib_solve(p);
    if (ref.termination <= 0) {
      ++alglib_failures;
      continue;
    }
    ++compared;
    const double scale = 1.0 + ref.x.lpNorm<Eigen::Infinity>();
    const double dx = (r.x - ref.x).lpNorm<Eigen::Infinity>() / scale;
    worst_dx = std::max(worst_dx, dx);
    EXPECT_LE(dx, 1e-6) << what;
    // Ours is the exact optimum: ALGLIB's objective cannot be lower, except by what its constraint
    // violation v (feasible only to its tolerance) buys: by duality f(x_ref) >= f* - |lambda|_1 max(v).
    const double f_ref = objective(p, ref.x);
    double violation = 0.0;
    if (p.A_eq.rows() > 0) violation = (p.A_eq * ref.x - p.b_eq).lpNorm<Eigen::Infinity>();
    if (p.A_in.rows() > 0) violation = std::max(violation, (p.b_in - p.A_in * ref.x).cwiseMax(0.0).maxCoeff());
    const double bought = (r.lambda_eq.lpNorm<1>() + r.lambda_in.lpNorm<1>()) * violation;
    EXPECT_LE(r.objective, f_ref + 1e-9 * (1.0 + std::abs(f_ref)) + bought) << what;
    EXPECT_NEAR(r.objective, f_ref, 1e-8 * (1.0 + std::abs(f_ref)) + bought) << what;
  }
  EXPECT_EQ(alglib_failures, 0);
  EXPECT_EQ(compared, kProblems);
  EXPECT_GT(with_active, kProblems * 9 / 10);  // the problems do exercise the active set
  std::printf("[ info ] %d problems vs ALGLIB: worst |dx|_inf/(1+|x|) %.2e, worst KKT %.2e\n",
              compared, worst_dx, worst_kkt);
}

// ---------------------------------------------------------------------------------------------
// Infeasible, non-convex, invalid

TEST(QpSolverTest, ContradictingInequalities) {
  QpProblem p;  // x >= 1 and x <= 0
  p.H = MatrixXd::Identity(1, 1);
  p.f = VectorXd::Zero(1);
  p.A_in.resize(2, 1);
  p.A_in << 1.0, -1.0;
  p.b_in = Eigen::Vector2d(1.0, 0.0);
  const QpResult r = QpSolver().solve(p);
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  EXPECT_FALSE(r.message.empty());
}

TEST(QpSolverTest, InconsistentEqualities) {
  QpProblem p;  // x0 + x1 = 1 and 2 x0 + 2 x1 = 3
  p.H = MatrixXd::Identity(2, 2);
  p.f = VectorXd::Zero(2);
  p.A_eq.resize(2, 2);
  p.A_eq << 1.0, 1.0, 2.0, 2.0;
  p.b_eq = Eigen::Vector2d(1.0, 3.0);
  const QpResult r = QpSolver().solve(p);
  EXPECT_EQ(r.status, QpStatus::Infeasible);
  EXPECT_NE(r.message.find("equality"), std::string::npos) << r.message;
}

TEST(QpSolverTest, EqualityContradictsInequality) {
  QpProblem p;  // x0 = 2, x0 <= 1
  p.H = MatrixXd::Identity(2, 2);
  p.f = VectorXd::Zero(2);
  p.A_eq = Eigen::RowVector2d(1.0, 0.0);
  p.b_eq = VectorXd::Constant(1, 2.0);
  p.A_in = Eigen::RowVector2d(-1.0, 0.0);
  p.b_in = VectorXd::Constant(1, -1.0);
  EXPECT_EQ(QpSolver().solve(p).status, QpStatus::Infeasible);
}

// Random problems made infeasible by a Farkas certificate: weights y >= 0 on a few inequality
// rows and w (any sign) on the equality rows, and one inequality row a = -(A_in'y + A_eq'w)
// with b chosen so that y'b_in + w'b_eq + b > 0. Summing the constraints with these weights
// gives 0 >= positive for every x.
TEST(QpSolverTest, RandomProvablyInfeasible) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.1, 1.0);
  QpSolver solver;
  QpResult r;
  for (int trial = 0; trial < 100; ++trial) {
    const Dims dims{34, trial % 2 == 0 ? 18 : 0, 56};
    QpProblem p = random_feasible(rng, dims);
    const int last = std::uniform_int_distribution<int>(0, dims.m_in - 1)(rng);
    Eigen::RowVectorXd a = Eigen::RowVectorXd::Zero(dims.n);
    double yb = 0.0;
    const int support = 1 + trial % 6;
    for (int k = 0; k < support; ++k) {
      int i = std::uniform_int_distribution<int>(0, dims.m_in - 1)(rng);
      if (i == last) i = (i + 1) % dims.m_in;
      const double y = uni(rng);
      a -= y * p.A_in.row(i);
      yb += y * p.b_in[i];
    }
    for (int j = 0; j < dims.m_eq; ++j) {
      const double w = g(rng);
      a -= w * p.A_eq.row(j);
      yb += w * p.b_eq[j];
    }
    p.A_in.row(last) = a;
    p.b_in[last] = 0.1 * (1.0 + std::abs(yb)) - yb;
    solver.solve(p, r);
    EXPECT_EQ(r.status, QpStatus::Infeasible) << "trial " << trial << ": " << r.message;
  }
}

TEST(QpSolverTest, RandomInconsistentEqualities) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  QpSolver solver;
  for (int trial = 0; trial < 20; ++trial) {
    QpProblem p = random_feasible(rng, {34, 18, 56});
    const int i = 17;  // replace the last row by a combination of the others, b off by 0.5
    Eigen::RowVectorXd a = Eigen::RowVectorXd::Zero(34);
    double b = 0.0;
    for (int j = 0; j < 17; ++j) {
      const double w = g(rng);
      a += w * p.A_eq.row(j);
      b += w * p.b_eq[j];
    }
    p.A_eq.row(i) = a;
    p.b_eq[i] = b + 0.5;
    EXPECT_EQ(solver.solve(p).status, QpStatus::Infeasible) << trial;
  }
}

TEST(QpSolverTest, NotConvex) {
  QpProblem p;
  p.f = VectorXd::Zero(2);
  p.H = Eigen::Vector2d(1.0, -1.0).asDiagonal();  // indefinite
  EXPECT_EQ(QpSolver().solve(p).status, QpStatus::NotConvex);
  p.H = Eigen::Vector2d(1.0, 0.0).asDiagonal();  // semidefinite
  EXPECT_EQ(QpSolver().solve(p).status, QpStatus::NotConvex);
  p.H = MatrixXd::Zero(2, 2);
  EXPECT_EQ(QpSolver().solve(p).status, QpStatus::NotConvex);
  p.H = -MatrixXd::Identity(2, 2);
  const QpResult r = QpSolver().solve(p);
  EXPECT_EQ(r.status, QpStatus::NotConvex);
  EXPECT_NE(r.message.find("H"), std::string::npos);
  // Rank-deficient Gram matrix M M' (34 x 34, rank 20): singular to working precision.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  MatrixXd M(34, 20);
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 34; ++i) M(i, j) = g(rng);
  p.H = M * M.transpose();
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  p.f = VectorXd::Ones(34);
  EXPECT_EQ(QpSolver().solve(p).status, QpStatus::NotConvex);
}

TEST(QpSolverTest, InvalidInputNamesTheMatrix) {
  const QpProblem good = box_problem();
  QpSolver solver;
  ASSERT_EQ(solver.solve(good).status, QpStatus::Optimal);
  auto expect_invalid = [&](const QpProblem& p, const std::string& name) {
    const QpResult r = solver.solve(p);
    EXPECT_EQ(r.status, QpStatus::InvalidInput) << name;
    EXPECT_EQ(r.message.rfind(name + " ", 0), 0u) << "message should start with " << name << ": "
                                                  << r.message;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  {
    QpProblem p = good;
    p.H(1, 1) = nan;
    expect_invalid(p, "H");
  }
  {
    QpProblem p = good;
    p.f[0] = inf;
    expect_invalid(p, "f");
  }
  {
    QpProblem p = good;
    p.A_in(3, 2) = nan;
    expect_invalid(p, "A_in");
  }
  {
    QpProblem p = good;
    p.b_in[0] = -inf;
    expect_invalid(p, "b_in");
  }
  {
    QpProblem p = good;
    p.A_eq = Eigen::RowVectorXd::Ones(5);
    p.b_eq = VectorXd::Constant(1, nan);
    expect_invalid(p, "b_eq");
    p.b_eq[0] = 1.0;
    p.A_eq(0, 4) = nan;
    expect_invalid(p, "A_eq");
  }
  {
    QpProblem p = good;
    p.H = MatrixXd::Identity(5, 4);
    expect_invalid(p, "H");
    p.H = MatrixXd::Identity(5, 5);
    p.H(0, 1) = 0.5;  // not symmetric
    expect_invalid(p, "H");
  }
  {
    QpProblem p = good;
    p.f = VectorXd::Zero(4);
    expect_invalid(p, "f");
  }
  {
    QpProblem p = good;
    p.A_in = MatrixXd::Ones(10, 4);
    expect_invalid(p, "A_in");
    p.A_in = MatrixXd::Ones(9, 5);
    expect_invalid(p, "A_in");
  }
  {
    QpProblem p = good;
    p.A_eq = MatrixXd::Ones(2, 5);
    p.b_eq = VectorXd::Ones(3);
    expect_invalid(p, "A_eq");
  }
  {
    QpProblem p;
    expect_invalid(p, "H");  // no variables
  }
  // The solver still works afterwards.
  EXPECT_EQ(solver.solve(good).status, QpStatus::Optimal);
}

// ---------------------------------------------------------------------------------------------
// Degenerate constraint sets: the optimum must equal that of the non-degenerate problem.

void expect_same_x(const QpResult& a, const QpResult& b, double tol, const std::string& what) {
  ASSERT_EQ(a.status, QpStatus::Optimal) << what << ": " << a.message;
  ASSERT_EQ(b.status, QpStatus::Optimal) << what << ": " << b.message;
  EXPECT_LE((a.x - b.x).lpNorm<Eigen::Infinity>(), tol * (1.0 + b.x.lpNorm<Eigen::Infinity>()))
      << what;
  EXPECT_NEAR(a.objective, b.objective, tol * (1.0 + std::abs(b.objective))) << what;
}

TEST(QpSolverTest, RedundantEqualities) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  QpSolver solver;
  for (int trial = 0; trial < 50; ++trial) {
    const QpProblem base = random_feasible(rng, {34, 18, 56});
    QpProblem p = base;
    // Append a duplicate row, a scaled row and a combination of all rows (consistent b).
    const int m = 18;
    p.A_eq.conservativeResize(m + 3, Eigen::NoChange);
    p.b_eq.conservativeResize(m + 3);
    p.A_eq.row(m) = base.A_eq.row(3);
    p.b_eq[m] = base.b_eq[3];
    p.A_eq.row(m + 1) = -2.5 * base.A_eq.row(7);
    p.b_eq[m + 1] = -2.5 * base.b_eq[7];
    VectorXd w(m);
    for (int j = 0; j < m; ++j) w[j] = g(rng);
    p.A_eq.row(m + 2) = w.transpose() * base.A_eq;
    p.b_eq[m + 2] = w.dot(base.b_eq);
    // Shuffle so that redundant rows are not always last.
    Eigen::PermutationMatrix<Eigen::Dynamic> perm(m + 3);
    perm.setIdentity();
    std::shuffle(perm.indices().data(), perm.indices().data() + m + 3, rng);
    p.A_eq = perm * p.A_eq;
    p.b_eq = perm * p.b_eq;
    const QpResult a = solver.solve(p);
    const QpResult b = QpSolver().solve(base);
    expect_same_x(a, b, 1e-9, "trial " + std::to_string(trial));
    expect_kkt(p, a, 1e-10, "redundant eq trial " + std::to_string(trial));
  }
}

TEST(QpSolverTest, DuplicatedInequalitiesAndZeroRows) {
  std::mt19937_64 rng(9);
  QpSolver solver;
  for (int trial = 0; trial < 50; ++trial) {
    const QpProblem base = random_feasible(rng, {34, 18, 56});
    const QpResult b = QpSolver().solve(base);
    ASSERT_EQ(b.status, QpStatus::Optimal);
    QpProblem p = base;
    // Duplicate every inequality active at the optimum (twice, once scaled by 3), and add zero
    // rows: 0 >= -1, 0 >= 0 and 0 = 0.
    std::vector<int> act;
    for (int i = 0; i < 56; ++i)
      if (b.lambda_in[i] > 0.0) act.push_back(i);
    ASSERT_FALSE(act.empty());
    const int extra = 2 * static_cast<int>(act.size()) + 2;
    p.A_in.conservativeResize(56 + extra, Eigen::NoChange);
    p.b_in.conservativeResize(56 + extra);
    int row = 56;
    for (int i : act) {
      p.A_in.row(row) = base.A_in.row(i);
      p.b_in[row++] = base.b_in[i];
      p.A_in.row(row) = 3.0 * base.A_in.row(i);
      p.b_in[row++] = 3.0 * base.b_in[i];
    }
    p.A_in.row(row).setZero();
    p.b_in[row++] = -1.0;
    p.A_in.row(row).setZero();
    p.b_in[row++] = 0.0;
    p.A_eq.conservativeResize(19, Eigen::NoChange);
    p.b_eq.conservativeResize(19);
    p.A_eq.row(18).setZero();
    p.b_eq[18] = 0.0;
    const QpResult a = solver.solve(p);
    expect_same_x(a, b, 1e-9, "trial " + std::to_string(trial));
    expect_kkt(p, a, 1e-10, "duplicated trial " + std::to_string(trial));
  }
  // A zero row that cannot hold: 0 >= 1.
  QpProblem p = box_problem();
  p.A_in.conservativeResize(11, Eigen::NoChange);
  p.b_in.conservativeResize(11);
  p.A_in.row(10).setZero();
  p.b_in[10] = 1.0;
  EXPECT_EQ(solver.solve(p).status, QpStatus::Infeasible);
  // And 0 = 1.
  p = box_problem();
  p.A_eq = Eigen::RowVectorXd::Zero(5);
  p.b_eq = VectorXd::Ones(1);
  EXPECT_EQ(solver.solve(p).status, QpStatus::Infeasible);
}

TEST(QpSolverTest, MoreActiveConstraintsThanVariables) {
  // x >= 0, y >= 0, x + y >= 0, x + 2y >= 0, pulled toward (-1, -1): optimum (0, 0), a vertex
  // where four constraints hold with equality (dual degenerate).
  QpProblem p;
  p.H = MatrixXd::Identity(2, 2);
  p.f = Eigen::Vector2d(1.0, 1.0);
  p.A_in.resize(4, 2);
  p.A_in << 1, 0, 0, 1, 1, 1, 1, 2;
  p.b_in = VectorXd::Zero(4);
  const QpResult r = QpSolver().solve(p);
  ASSERT_EQ(r.status, QpStatus::Optimal) << r.message;
  EXPECT_NEAR(r.x[0], 0.0, 1e-14);
  EXPECT_NEAR(r.x[1], 0.0, 1e-14);
  EXPECT_LE(r.active_constraints, 2);
  expect_kkt(p, r, 1e-14, "vertex");
}

// ---------------------------------------------------------------------------------------------
// Workspace

TEST(QpSolverTest, ReSolveAllocatesNothing) {
#if defined(PHD_COUNTS_ALLOCATIONS)
  std::mt19937_64 rng(1);
  const QpProblem p1 = random_feasible(rng, {34, 18, 56});
  const QpProblem p2 = random_feasible(rng, {34, 18, 56});
  QpSolver solver;
  QpResult r;
  solver.solve(p1, r);  // sizes the workspace and the result
  ASSERT_EQ(r.status, QpStatus::Optimal);
  const long before = g_allocations.load();
  solver.solve(p2, r);
  solver.solve(p1, r);
  const long after = g_allocations.load();
  EXPECT_EQ(r.status, QpStatus::Optimal);
  EXPECT_EQ(after - before, 0);
  // The counter does see Eigen's allocations (so the test can fail).
  const long b2 = g_allocations.load();
  VectorXd v(100);
  v.setZero();
  EXPECT_GT(g_allocations.load() - b2, 0);
#else
  GTEST_SKIP() << "allocation counting needs glibc";
#endif
}

TEST(QpSolverTest, ChangingSizesAndCopies) {
  std::mt19937_64 rng(2);
  QpSolver solver;
  for (const Dims d : {Dims{34, 18, 56}, Dims{12, 4, 40}, Dims{40, 28, 60}, Dims{34, 18, 56}}) {
    const QpProblem p = random_feasible(rng, d);
    const QpResult a = solver.solve(p);
    QpSolver copy = solver;
    const QpResult b = copy.solve(p);
    QpSolver moved = std::move(copy);
    const QpResult c = moved.solve(p);
    ASSERT_EQ(a.status, QpStatus::Optimal);
    EXPECT_EQ((a.x - b.x).lpNorm<Eigen::Infinity>(), 0.0);
    EXPECT_EQ((a.x - c.x).lpNorm<Eigen::Infinity>(), 0.0);
  }
}

// ---------------------------------------------------------------------------------------------
// Warm start

// Next tick of a slowly varying problem: H (kept symmetric), f, b_eq, b_in change by ~rel.
void perturb(std::mt19937_64& rng, QpProblem& p, double rel) {
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = static_cast<int>(p.H.rows());
  MatrixXd E(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) E(i, j) = g(rng);
  p.H += (rel / std::sqrt(2.0 * n)) * (E + E.transpose()).cwiseProduct(p.H.cwiseAbs());
  p.H = 0.5 * (p.H + p.H.transpose());
  for (int i = 0; i < n; ++i) p.f[i] += rel * (std::abs(p.f[i]) + 0.1) * g(rng);
  for (int i = 0; i < p.b_eq.size(); ++i) p.b_eq[i] += rel * (std::abs(p.b_eq[i]) + 0.1) * g(rng);
  for (int i = 0; i < p.b_in.size(); ++i) p.b_in[i] += rel * (std::abs(p.b_in[i]) + 0.1) * g(rng);
}

double rel_dx(const VectorXd& a, const VectorXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / (1.0 + b.lpNorm<Eigen::Infinity>());
}

TEST(QpSolverTest, WarmStartTickSequencesMatchColdAndAlglib) {
  std::mt19937_64 rng(777);
  // DynWbc's sizes (default and eliminated forms), the original benchmark size, a small one.
  const Dims sizes[] = {{40, 18, 44}, {28, 6, 44}, {34, 18, 56}, {12, 3, 30}};
  QpSolver cold_solver, warm_solver;
  QpResult cold, warm;
  QpWarmStart hint;
  long ticks = 0, kept = 0, fast = 0, cold_iterations = 0, warm_iterations = 0, alglib = 0;
  long infeasible = 0;
  double worst_dx = 0.0, worst_ref = 0.0;
  for (const Dims& d : sizes) {
    for (int sequence = 0; sequence < 3; ++sequence) {
      QpProblem p = random_feasible(rng, d);
      hint.clear();
      for (int tick = 0; tick < 60; ++tick) {
        if (tick > 0) perturb(rng, p, sequence == 2 ? 1e-2 : 1e-3);
        const std::string what = "n=" + std::to_string(d.n) + " seq " + std::to_string(sequence) +
                                 " tick " + std::to_string(tick);
        cold_solver.solve(p, cold);
        warm_solver.solve(p, warm, &hint);
        if (cold.status == QpStatus::Infeasible) {
          // The random walk of b (1e-2 sequences) can make a tight problem infeasible.
          EXPECT_EQ(warm.status, QpStatus::Infeasible) << what;
          ++infeasible;
          continue;
        }
        ASSERT_EQ(cold.status, QpStatus::Optimal) << what << ": " << cold.message;
        ASSERT_EQ(warm.status, QpStatus::Optimal) << what << ": " << warm.message;
        expect_kkt(p, warm, 1e-10, what);
        const double dx = rel_dx(warm.x, cold.x);
        worst_dx = std::max(worst_dx, dx);
        EXPECT_LE(dx, 1e-9) << what;
        EXPECT_NEAR(warm.objective, cold.objective, 1e-9 * (1.0 + std::abs(cold.objective))) << what;
        EXPECT_EQ(warm.active_constraints, static_cast<int>(warm.active_set.size()));
        for (int i = 0; i < d.m_in; ++i) {
          const bool in_set = std::find(warm.active_set.begin(), warm.active_set.end(), i) !=
                              warm.active_set.end();
          if (!in_set) {
            EXPECT_EQ(warm.lambda_in[i], 0.0) << what;
          }
        }
        if (tick % 15 == 7) {
          const Reference ref = alglib_solve(p);
          ASSERT_GT(ref.termination, 0) << what;
          const double dr = rel_dx(warm.x, ref.x);
          worst_ref = std::max(worst_ref, dr);
          EXPECT_LE(dr, 1e-6) << what;
          ++alglib;
        }
        if (tick > 0) {
          ++ticks;
          kept += warm.warm_started ? 1 : 0;
          // Fast path: the hinted set was taken at once and was optimal (one change per row).
          fast += warm.iterations == d.m_eq + warm.active_constraints ? 1 : 0;
          cold_iterations += cold.iterations;
          warm_iterations += warm.iterations;
        }
        hint.active_in = warm.active_set;
      }
    }
  }
  EXPECT_EQ(kept, ticks);                // no warm solve had to be redone cold
  EXPECT_GT(fast, ticks * 7 / 10);       // and most ticks reuse the previous active set
  EXPECT_LT(warm_iterations, cold_iterations);
  EXPECT_GT(ticks, 500);  // enough optimal ticks compared (the rest: both report Infeasible)
  std::printf("[ info ] %ld warm ticks: worst |dx| vs cold %.2e, vs ALGLIB (%ld) %.2e; "
              "active-set changes cold %.1f warm %.1f per tick; %ld/%ld on the fast path; "
              "%ld infeasible ticks (both say so)\n",
              ticks, worst_dx, alglib, worst_ref, double(cold_iterations) / ticks,
              double(warm_iterations) / ticks, fast, ticks, infeasible);
}

TEST(QpSolverTest, WarmStartWithStaleOrGarbageHints) {
  std::mt19937_64 rng(4242);
  QpSolver solver;
  QpResult cold, warm, other;
  for (int trial = 0; trial < 40; ++trial) {
    const Dims d = trial % 2 == 0 ? Dims{40, 18, 44} : Dims{28, 6, 44};
    const QpProblem p = random_feasible(rng, d);
    const QpProblem q = random_feasible(rng, d);  // a different problem: a stale hint
    solver.solve(p, cold);
    ASSERT_EQ(cold.status, QpStatus::Optimal);
    solver.solve(q, other);
    ASSERT_EQ(other.status, QpStatus::Optimal);
    std::uniform_int_distribution<int> any(-5, d.m_in + 5);
    std::vector<QpWarmStart> hints(6);
    hints[0].active_in = other.active_set;                   // stale: another problem's optimum
    for (int i = 0; i < d.m_in; ++i) hints[1].active_in.push_back(i);  // every row
    for (int i = 0; i < 60; ++i) hints[2].active_in.push_back(any(rng));  // junk, out of range
    hints[3].active_in = cold.active_set;                     // exact, but duplicated
    hints[3].active_in.insert(hints[3].active_in.end(), cold.active_set.begin(), cold.active_set.end());
    hints[4].active_in = cold.active_set;                     // exact, reversed
    std::reverse(hints[4].active_in.begin(), hints[4].active_in.end());
    hints[5].active_in = cold.active_set;                     // exact minus one plus a wrong row
    if (!hints[5].active_in.empty()) hints[5].active_in.pop_back();
    for (int i = 0; i < d.m_in; ++i)
      if (std::find(cold.active_set.begin(), cold.active_set.end(), i) == cold.active_set.end()) {
        hints[5].active_in.push_back(i);
        break;
      }
    for (std::size_t h = 0; h < hints.size(); ++h) {
      const std::string what = "trial " + std::to_string(trial) + " hint " + std::to_string(h);
      solver.solve(p, warm, &hints[h]);
      ASSERT_EQ(warm.status, QpStatus::Optimal) << what << ": " << warm.message;
      EXPECT_LE(rel_dx(warm.x, cold.x), 1e-9) << what;
      EXPECT_NEAR(warm.objective, cold.objective, 1e-9 * (1.0 + std::abs(cold.objective))) << what;
      expect_kkt(p, warm, 1e-10, what);
    }
  }
}

TEST(QpSolverTest, WarmStartOnDegenerateAndInfeasibleProblems) {
  QpSolver solver;
  QpResult cold, warm;
  // Redundant equalities (the bulk start must fall back to the one-by-one path).
  std::mt19937_64 rng(99);
  QpProblem p = random_feasible(rng, {20, 6, 30});
  p.A_eq.conservativeResize(8, Eigen::NoChange);
  p.b_eq.conservativeResize(8);
  p.A_eq.row(6) = 2.0 * p.A_eq.row(1);
  p.b_eq[6] = 2.0 * p.b_eq[1];
  p.A_eq.row(7) = p.A_eq.row(0) + p.A_eq.row(3);
  p.b_eq[7] = p.b_eq[0] + p.b_eq[3];
  solver.solve(p, cold);
  ASSERT_EQ(cold.status, QpStatus::Optimal) << cold.message;
  QpWarmStart hint;
  hint.active_in = cold.active_set;
  solver.solve(p, warm, &hint);
  ASSERT_EQ(warm.status, QpStatus::Optimal) << warm.message;
  EXPECT_LE(rel_dx(warm.x, cold.x), 1e-9);
  expect_kkt(p, warm, 1e-10, "redundant equalities, warm");
  // Duplicated inequality rows in the optimal set: the hint holds dependent normals.
  QpProblem b = box_problem();
  b.A_in.conservativeResize(12, Eigen::NoChange);
  b.b_in.conservativeResize(12);
  b.A_in.row(10) = b.A_in.row(0);  // x0 >= -1 twice (active: c0 = -3)
  b.b_in[10] = b.b_in[0];
  b.A_in.row(11) = 3.0 * b.A_in.row(8);  // -x3 >= -4 scaled (active: c3 = 7)
  b.b_in[11] = 3.0 * b.b_in[8];
  solver.solve(b, cold);
  ASSERT_EQ(cold.status, QpStatus::Optimal);
  hint.active_in = {0, 10, 8, 11, 3, 4};
  solver.solve(b, warm, &hint);
  ASSERT_EQ(warm.status, QpStatus::Optimal) << warm.message;
  EXPECT_LE(rel_dx(warm.x, cold.x), 1e-12);
  expect_kkt(b, warm, 1e-12, "duplicated rows, warm");
  // Infeasible: x >= 1 and -x >= 0 (x <= 0); warm or cold, the same verdict.
  QpProblem inf;
  inf.H = MatrixXd::Identity(1, 1);
  inf.f = VectorXd::Zero(1);
  inf.A_in = (MatrixXd(2, 1) << 1.0, -1.0).finished();
  inf.b_in = (VectorXd(2) << 1.0, 0.0).finished();
  hint.active_in = {1, 0};
  solver.solve(inf, warm, &hint);
  EXPECT_EQ(warm.status, QpStatus::Infeasible);
  EXPECT_FALSE(warm.warm_started);  // a failed warm attempt is redone cold
}

TEST(QpSolverTest, WarmReSolveAllocatesNothing) {
#if defined(PHD_COUNTS_ALLOCATIONS)
  std::mt19937_64 rng(5);
  QpProblem p = random_feasible(rng, {40, 18, 44});
  QpSolver solver;
  QpResult r;
  QpWarmStart hint;
  hint.active_in.reserve(44);
  solver.solve(p, r, &hint);
  ASSERT_EQ(r.status, QpStatus::Optimal);
  hint.active_in = r.active_set;
  perturb(rng, p, 1e-3);
  const long before = g_allocations.load();
  for (int tick = 0; tick < 3; ++tick) {
    solver.solve(p, r, &hint);
    hint.active_in = r.active_set;
  }
  const long after = g_allocations.load();
  EXPECT_EQ(r.status, QpStatus::Optimal);
  EXPECT_EQ(after - before, 0);
#else
  GTEST_SKIP() << "allocation counting needs glibc";
#endif
}

// DynWbc keeps the previous tick's active set (QpWarmStart): over slowly varying DRACO-sized
// states its outputs equal those of a controller solving every tick cold (a fresh DynWbc).
TEST(QpSolverTest, DynWbcWarmStartAcrossTicksMatchesCold) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> g(0.0, 1.0);
  auto gauss = [&](int r, int c) {
    MatrixXd m(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) m(i, j) = g(rng);
    return m;
  };
  for (const bool eliminate : {false, true}) {
    DynWbcParams params;
    params.friction_coefficient = 0.3;
    params.torque_max_Nm = 30.0;  // active torque bounds and pyramid faces
    params.eliminate_contact_accelerations = eliminate;
    const int nv = 16, k = 4;
    FloatingBaseState s;
    s.q_joints = gauss(10, 1);
    s.qdot = gauss(nv, 1);
    const MatrixXd A = gauss(nv, nv);
    s.M = A * A.transpose() / nv + MatrixXd::Identity(nv, nv);
    MatrixXd Jc(3 * k, nv);
    for (int c = 0; c < k; ++c) {
      PointJacobian pj;
      pj.name = "c";
      pj.name += std::to_string(c);
      pj.J = gauss(3, nv);
      pj.Jdot_qdot = 0.1 * gauss(3, 1);
      Jc.middleRows(3 * c, 3) = pj.J;
      s.contacts.push_back(pj);
    }
    s.h = Jc.transpose() * Eigen::Vector3d(60.0, -45.0, 80.0).replicate(k, 1) + gauss(nv, 1);
    VectorXd qdd = gauss(nv, 1);
    DynWbc warm(params);
    int optimal = 0, with_active = 0;
    long warm_iterations = 0, cold_iterations = 0;
    for (int tick = 0; tick < 80; ++tick) {
      s.M += 1e-3 * (MatrixXd::Identity(nv, nv) * g(rng));
      s.h += 1e-2 * gauss(nv, 1);
      qdd += 1e-2 * gauss(nv, 1);
      for (auto& c : s.contacts) c.J += 1e-3 * gauss(3, nv);
      DynWbc cold(params);
      const DynWbcResult rc = cold.solve(s, qdd);
      const DynWbcResult& rw = warm.solve(s, qdd);
      ASSERT_EQ(rw.status, rc.status) << "tick " << tick << ": " << rw.message;
      if (rc.status != QpStatus::Optimal) continue;
      ++optimal;
      if (rc.active_constraints > 0) ++with_active;
      EXPECT_EQ(rw.active_constraints, rc.active_constraints) << "tick " << tick;
      const double scale = 1.0 + rc.tau_wbc_Nm.norm() + rc.contact_forces_N.norm();
      EXPECT_LE((rw.tau_wbc_Nm - rc.tau_wbc_Nm).norm(), 1e-9 * scale) << "tick " << tick;
      EXPECT_LE((rw.contact_forces_N - rc.contact_forces_N).norm(), 1e-9 * scale) << "tick " << tick;
      EXPECT_LE((rw.delta_qdd - rc.delta_qdd).norm(), 1e-9 * scale) << "tick " << tick;
      EXPECT_NEAR(rw.objective, rc.objective, 1e-9 * (1.0 + std::abs(rc.objective)));
      if (tick > 0) {
        warm_iterations += rw.iterations;
        cold_iterations += rc.iterations;
      }
    }
    EXPECT_GE(optimal, 70) << "eliminate " << eliminate;
    EXPECT_GE(with_active, optimal * 9 / 10);
    EXPECT_LE(warm_iterations, cold_iterations);
    std::printf("[ info ] DynWbc (%d variables) %d ticks: active-set changes cold %.1f warm %.1f\n",
                eliminate ? 28 : 40, optimal, double(cold_iterations) / std::max(1, optimal - 1),
                double(warm_iterations) / std::max(1, optimal - 1));
  }
}

TEST(QpSolverTest, StatusNames) {
  EXPECT_STREQ(to_string(QpStatus::Optimal), "Optimal");
  EXPECT_STREQ(to_string(QpStatus::Infeasible), "Infeasible");
  EXPECT_STREQ(to_string(QpStatus::NotConvex), "NotConvex");
  EXPECT_STREQ(to_string(QpStatus::InvalidInput), "InvalidInput");
  EXPECT_STREQ(to_string(QpStatus::MaxIterations), "MaxIterations");
  EXPECT_STREQ(to_string(QpStatus::NumericalError), "NumericalError");
}

}  // namespace
}  // namespace phd::ctrl
