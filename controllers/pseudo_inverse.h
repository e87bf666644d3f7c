// SPDX-License-Identifier: BSD-3-Clause
// Truncated pseudo-inverse of a dense matrix, singular values below a threshold dropped.
//
//   J = U S V'  (m x n),   J^+ = V S_k^-1 U'   with  S_k^-1 = diag(1/s_i if s_i >= threshold else 0).
//
// Computed through the symmetric eigenproblem of the smaller Gram matrix (the SVD's squares):
//   m <= n:  J J' = U S^2 U',  J^+ = J' U S_k^-2 U'
//   m >  n:  J' J = V S^2 V',  J^+ = V S_k^-2 V' J'
// which is exact (not damped) and cheaper than a Jacobi SVD at whole-body sizes (m <= 16). Singular
// values come out as sqrt(eigenvalues); eigenvalues are accurate to ~1e-16 s_max^2, so thresholds
// down to ~1e-6 s_max are meaningful. The workspace is kept: re-computing for the same shape
// allocates nothing.
//
// Fast path (the common case of a well-conditioned task): with G the Gram matrix, a Cholesky factor
// gives G^-1 (small_dense.h's kernels, for the Gram matrix and the products as well) and
// s_min^2 = lambda_min(G) >= 1 / trace(G^-1)  (trace(G^-1) = sum 1/lambda_i). When that
// bound already clears the threshold, every singular value is kept and J^+ = J' G^-1 (or G^-1 J')
// exactly, with no eigensolver; otherwise the eigen path above decides the rank. And when
// trace(G) = |J|_F^2 >= s_max^2 is below threshold^2, the rank is 0 at once (a task left no null space).
#pragma once

#include <Eigen/Dense>

namespace phd::ctrl {

class PseudoInverse {
 public:
  // Writes J^+ [n x m] into `J_pinv` and returns the rank kept (number of s_i >= threshold).
  // threshold is an absolute singular value in J's units (>= 0).
  int compute(const Eigen::Ref<const Eigen::MatrixXd>& J, double threshold, Eigen::MatrixXd& J_pinv);
  // Smallest kept singular value of the last compute() (0 if the rank was 0). After a fast-path
  // compute() it is found here, on demand, from the Gram matrix's eigenvalues.
  double smallest_kept_singular_value() const;
  // Whether the last compute() took the Cholesky fast path (all singular values clear the threshold).
  bool last_was_fast_path() const { return fast_; }

 private:
  Eigen::MatrixXd gram_;
  Eigen::MatrixXd factor_;  // inverse Cholesky factor of the Gram matrix (fast path workspace)
  bool fast_ = false;
  Eigen::MatrixXd scaled_;  // eigenvectors scaled by S_k^-2
  Eigen::MatrixXd ginv_j_;  // [m x n] G^-1 J (fast path, wide J)
  Eigen::MatrixXd inner_;   // U S_k^-2 U'
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig_;
  double smallest_kept_ = 0.0;
};

}  // namespace phd::ctrl
