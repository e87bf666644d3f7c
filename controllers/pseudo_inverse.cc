#include "controllers/pseudo_inverse.h"

#include <cmath>

namespace phd::ctrl {

int PseudoInverse::compute(const Eigen::Ref<const Eigen::MatrixXd>& J, double threshold,
                           Eigen::MatrixXd& J_pinv) {
  const Eigen::Index m = J.rows();
  const Eigen::Index n = J.cols();
  J_pinv.resize(n, m);
  smallest_kept_ = 0.0;
  if (m == 0 || n == 0) return 0;
  const bool wide = m <= n;
  const Eigen::Index k = wide ? m : n;
  gram_.resize(k, k);
  if (wide) {
    gram_.noalias() = J * J.transpose();
  } else {
    gram_.noalias() = J.transpose() * J;
  }
  eig_.compute(gram_, Eigen::ComputeEigenvectors);
  const double t2 = threshold * threshold;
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

}  // namespace phd::ctrl
