// SPDX-License-Identifier: BSD-3-Clause
// Dense convex quadratic programme, solved by a Goldfarb-Idnani dual active-set method.
//
//   minimise   1/2 x' H x + f' x
//   subject to A_eq x  = b_eq
//              A_in x >= b_in
//
// H must be symmetric positive definite (the dual method starts from the unconstrained optimum).
// Sizes: x [n], A_eq [m_eq x n], A_in [m_in x n]. The solver keeps its workspace between calls, so
// re-solving problems of the same size allocates nothing (use the solve(problem, result) overload
// with a reused QpResult to avoid the result's own allocations as well).
//
// Multipliers follow   H x + f = A_eq' lambda_eq + A_in' lambda_in,   lambda_in >= 0.
//
// Warm start (solve(problem, result, &warm)): a sequence of similar problems (one per control
// tick) is solved faster by first offering the dual method the previous optimum's active
// inequalities, in order, before its usual most-violated choice. It changes only the order in
// which constraints enter, so the optimum is the same (to rounding) whatever the hint holds: a
// stale or garbage hint (indices out of range, duplicates, inactive rows) costs iterations,
// never correctness; a warm solve that does not end Optimal is redone cold.
// The algorithm and its tolerances are described in qp_solver.cc.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

namespace phd::ctrl {

struct QpProblem {
  Eigen::MatrixXd H;      // [n x n] symmetric positive definite
  Eigen::VectorXd f;      // [n]
  Eigen::MatrixXd A_eq;   // [m_eq x n]   (0 x 0 is accepted for m_eq = 0)
  Eigen::VectorXd b_eq;   // [m_eq]
  Eigen::MatrixXd A_in;   // [m_in x n]   (0 x 0 is accepted for m_in = 0)
  Eigen::VectorXd b_in;   // [m_in]
};

// Optimal        x is the unique optimum.
// Infeasible     the constraints admit no x (inconsistent equalities, or inequalities that
//                cannot hold together with them).
// NotConvex      H is not positive definite (LLT fails, or a pivot is negligible: H singular).
// InvalidInput   size mismatch, non-finite entry, or H not symmetric (relative 1e-9); the
//                message names the matrix.
// MaxIterations  the active-set iteration cap 10*(m_eq+m_in)+50 was reached.
// NumericalError the final check found the iterate inaccurate (extremely ill-conditioned data);
//                x is the last iterate. (Extension of the original interface.)
enum class QpStatus { Optimal, Infeasible, NotConvex, InvalidInput, MaxIterations, NumericalError };
const char* to_string(QpStatus status);

struct QpResult {
  QpStatus status = QpStatus::InvalidInput;
  Eigen::VectorXd x;          // [n] the optimum when status == Optimal
  double objective = 0.0;     // 1/2 x'Hx + f'x at x
  int iterations = 0;         // active-set changes
  int active_constraints = 0; // inequalities active at the optimum
  std::string message;        // why, when not Optimal
  Eigen::VectorXd lambda_eq;  // [m_eq] equality multipliers (0 for a skipped redundant row)
  Eigen::VectorXd lambda_in;  // [m_in] inequality multipliers, >= 0, 0 when inactive
  // Indices (rows of A_in) of the active_constraints active inequalities, in active-set order
  // (capacity m_in is reserved, so re-solves do not allocate). Feed it to QpWarmStart.
  std::vector<int> active_set;
  bool warm_started = false;  // a warm start was given and its solve was kept (no cold redo)
};

// Hint for the next solve: inequality rows tried first, in this order (typically the previous
// solve's result.active_set; assigning one std::vector to another reuses its capacity).
struct QpWarmStart {
  std::vector<int> active_in;
  void clear() { active_in.clear(); }
};

class QpSolver {
 public:
  QpSolver();
  ~QpSolver();
  // Copies get a workspace of their own (the workspace is only a cache); moves take it along.
  QpSolver(const QpSolver& other);
  QpSolver& operator=(const QpSolver& other);
  QpSolver(QpSolver&& other) noexcept;
  QpSolver& operator=(QpSolver&& other) noexcept;

  QpResult solve(const QpProblem& problem);
  // Same, writing into `result`; when result's vectors already have the right sizes and the
  // status is Optimal, nothing is allocated. Never throws (bar std::bad_alloc on first use).
  void solve(const QpProblem& problem, QpResult& result);
  // Warm-started solve (see the header comment); warm == nullptr is the cold solve above.
  void solve(const QpProblem& problem, QpResult& result, const QpWarmStart* warm);

 private:
  struct Workspace;
  // One attempt; false when a warm attempt must be redone cold.
  bool solve_once(const QpProblem& problem, QpResult& result, const QpWarmStart* warm);
  std::unique_ptr<Workspace> ws_;
};

}  // namespace phd::ctrl
