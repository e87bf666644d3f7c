// SPDX-License-Identifier: BSD-3-Clause
#include "controllers/pseudo_inverse.h"

#include <cmath>

#include "controllers/small_dense.h"

namespace phd::ctrl {

int PseudoInverse::compute(const Eigen::Ref<const Eigen::MatrixXd>& J, double threshold,
                           Eigen::MatrixXd& J_pinv) {
  const Eigen::Index m = J.rows();
  const Eigen::Index n = J.cols();
  J_pinv.resize(n, m);
  smallest_kept_ = 0.0;
  fast_ = false;
  if (m == 0 || n == 0) return 0;
  const bool wide = m <= n;
  const Eigen::Index k = wide ? m : n;
  const double t2 = threshold * threshold;
  // s_max^2 <= trace(G) = |J|_F^2: nothing clears the threshold (e.g. a task with no null space left),
  // known before the Gram matrix is formed.
  if (J.squaredNorm() < t2) {
    J_pinv.setZero();
    return 0;
  }
  gram_.setZero(k, k);
  if (wide) {
    gram_nt_add(gram_, J);  // J J'
  } else {
    gram_tn_add(gram_, J);  // J' J
  }
  if (spd_inverse(gram_, factor_, inner_)) {  // inner_ = G^-1
    const double lambda_min_bound = 1.0 / inner_.trace();
    // lambda_max <= trace(G): the bound also clears the eigen path's relative 1e-13 cut on s.
    if (std::isfinite(lambda_min_bound) && lambda_min_bound > 0.0 && lambda_min_bound >= t2 &&
        lambda_min_bound > 1e-26 * gram_.trace()) {
      fast_ = true;
      if (wide) {
        // J' G^-1 = (G^-1 J)': the axpy-form product, then a transposed copy.
        ginv_j_.setZero(m, n);
        mul_add(ginv_j_, inner_, J);
        J_pinv = ginv_j_.transpose();
      } else {
        J_pinv.setZero();
        mul_nt_add(J_pinv, inner_, J);  // G^-1 J'
      }
      return static_cast<int>(k);
    }
  }
  eig_.compute(gram_, Eigen::ComputeEigenvectors);
  scaled_.resize(k, k);
  int rank = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    const double s2 = eig_.eigenvalues()(i);
    // Keep s_i >= threshold; a zero threshold still drops the numerically null directions.
    if (s2 > 0.0 && s2 >= t2 && std::sqrt(s2) > 1e-13 * std::sqrt(std::abs(eig_.eigenvalues()(k - 1)))) {
      scaled_.col(i) = eig_.eigenvectors().col(i) / s2;
      if (rank == 0) smallest_kept_ = std::sqrt(s2);
      ++rank;
    } else {
      scaled_.col(i).setZero();
    }
  }
  inner_.resize(k, k);
  inner_.noalias() = scaled_ * eig_.eigenvectors().transpose();
  if (wide) {
    J_pinv.noalias() = J.transpose() * inner_;
  } else {
    J_pinv.noalias() = inner_ * J.transpose();
  }
  return rank;
}

double PseudoInverse::smallest_kept_singular_value() const {
  if (!fast_) return smallest_kept_;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> values(gram_, Eigen::EigenvaluesOnly);
  return std::sqrt(values.eigenvalues()(0));
}

}  // namespace phd::ctrl
