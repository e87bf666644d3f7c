// Dense convex quadratic programme, solved by a Goldfarb-Idnani dual active-set method.
//
//   minimise   1/2 x' H x + f' x
//   subject to A_eq x  = b_eq
//              A_in x >= b_in
//
// H must be symmetric positive definite (the dual method starts from the unconstrained optimum).
// Sizes: x [n], A_eq [m_eq x n], A_in [m_in x n]. The solver keeps its workspace between calls, so
// re-solving problems of the same size allocates nothing.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>

namespace phd::ctrl {

struct QpProblem {
  Eigen::MatrixXd H;      // [n x n] symmetric positive definite
  Eigen::VectorXd f;      // [n]
  Eigen::MatrixXd A_eq;   // [m_eq x n]
  Eigen::VectorXd b_eq;   // [m_eq]
  Eigen::MatrixXd A_in;   // [m_in x n]
  Eigen::VectorXd b_in;   // [m_in]
};

enum class QpStatus { Optimal, Infeasible, NotConvex, InvalidInput, MaxIterations };
const char* to_string(QpStatus status);

struct QpResult {
  QpStatus status = QpStatus::InvalidInput;
  Eigen::VectorXd x;          // [n] the optimum when status == Optimal
  double objective = 0.0;     // 1/2 x'Hx + f'x at x
  int iterations = 0;         // active-set changes
  int active_constraints = 0; // inequalities active at the optimum
  std::string message;        // why, when not Optimal
};

class QpSolver {
 public:
  QpResult solve(const QpProblem& problem);

 private:
  struct Workspace;
  std::shared_ptr<Workspace> ws_;
};

}  // namespace phd::ctrl
