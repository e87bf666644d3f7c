#include "controllers/mass_dependent_damping.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace phd::ctrl {
namespace {

// f(A) = V f(D) V' from a computed eigendecomposition A = V D V', f applied to the eigenvalues;
// tmp is workspace.
template <class F>
void apply_function(const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& eig, F f, Eigen::MatrixXd& tmp,
                    Eigen::MatrixXd& out) {
  const Eigen::Index m = eig.eigenvalues().size();
  const double lmax = eig.eigenvalues().cwiseAbs().maxCoeff();
  tmp.resize(m, m);
  for (Eigen::Index i = 0; i < m; ++i) tmp.col(i) = eig.eigenvectors().col(i) * f(eig.eigenvalues()(i), lmax);
  out.resize(m, m);
  out.noalias() = tmp * eig.eigenvectors().transpose();
}

// The same, decomposing the symmetric matrix A first.
template <class F>
void symmetric_function(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& eig, const Eigen::MatrixXd& A, F f,
                        Eigen::MatrixXd& tmp, Eigen::MatrixXd& out) {
  eig.compute(A, Eigen::ComputeEigenvectors);
  apply_function(eig, f, tmp, out);
}

// Whether every off-diagonal entry is exactly zero (a joint-space stiffness usually is diagonal).
bool is_diagonal(const Eigen::MatrixXd& A) {
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    for (Eigen::Index i = 0; i < A.rows(); ++i)
      if (i != j && A(i, j) != 0.0) return false;
  return true;
}

// A <- (A + A')/2 without a temporary.
void symmetrize(Eigen::MatrixXd& A) {
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    for (Eigen::Index i = j + 1; i < A.rows(); ++i) A(i, j) = A(j, i) = 0.5 * (A(i, j) + A(j, i));
}

}  // namespace

void MassDependentDampingParams::validate() const {
  if (!(std::isfinite(zeta) && zeta > 0.0)) {
    throw std::invalid_argument("zeta: expected a finite number > 0, got " + std::to_string(zeta));
  }
  if (!(std::isfinite(singular_value_threshold) && singular_value_threshold >= 0.0 &&
        singular_value_threshold < 1.0)) {
    throw std::invalid_argument("singular_value_threshold: expected a number in [0, 1), got " +
                                std::to_string(singular_value_threshold));
  }
}

MassDependentDamping::MassDependentDamping(const MassDependentDampingParams& params) : params_(params) {
  params_.validate();
}

bool MassDependentDamping::compute_null_space_form(const Eigen::MatrixXd& M, const Eigen::MatrixXd& J_c,
                                                   const Eigen::MatrixXd& J_e, const Eigen::MatrixXd& K,
                                                   Eigen::MatrixXd& B) {
  const Eigen::Index nv = M.rows(), m = J_e.rows(), c = J_c.rows();
  if (c == 0 || m == 0) return false;
  // Rank of J_c with a clear gap: |R_ii| above 1e-6 |R_00| (kept) or below 1e-12 |R_00| (zero).
  JcT_ = J_c.transpose();
  qr_.compute(JcT_);
  const Eigen::Index k = std::min(nv, c);
  const double r00 = std::abs(qr_.matrixQR()(0, 0));
  if (!(r00 > 0.0)) return false;
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    const double rii = std::abs(qr_.matrixQR()(i, i));
    if (rii > 1e-6 * r00) {
      if (r != i) return false;  // (pivoted: magnitudes do not increase, so this cannot happen)
      ++r;
    } else if (!(rii < 1e-12 * r00)) {
      return false;
    }
  }
  const Eigen::Index nz = nv - r;
  if (nz <= 0 || nz >= m) return false;
  Z_.setZero(nv, nz);                         // Q [0; I] = Q's last nz columns: an orthonormal
  Z_.bottomRows(nz).setIdentity();            // basis of null(J_c), [nv x nz]
  qr_.householderQ().applyThisOnTheLeft(Z_, hh_work_);  // (applyOnTheLeft would allocate its workspace)
  MZ_.noalias() = M * Z_;
  S_.noalias() = Z_.transpose() * MZ_;        // Z' M Z
  llt_S_.compute(S_);
  if (llt_S_.info() != Eigen::Success) return false;
  Ze_.noalias() = J_e * Z_;                   // [m x nz]
  F_.noalias() = Ze_.transpose() * Ze_;
  llt_Ze_.compute(F_);
  if (llt_Ze_.info() != Eigen::Success) return false;
  // E = Z_e (Z_e' Z_e)^-1 L_z, so that E E' = (J_e Lambda^-1 J_e')^+ = M_c.
  Lz_ = llt_S_.matrixL();                     // dense L_z (upper part zero)
  llt_Ze_.solveInPlace(Lz_);                  // (Z_e' Z_e)^-1 L_z
  E_.noalias() = Ze_ * Lz_;
  // The general path's cuts: P's nonzero eigenvalues (those of (Z_e L_z^-T)'(Z_e L_z^-T)) above
  // rel * max, W^2's (those of E' K^-1 E) above 1e-12 * max. Otherwise it runs instead.
  C_ = Ze_.transpose();
  llt_S_.matrixL().solveInPlace(C_);          // L_z^-1 Z_e' = (Z_e L_z^-T)'
  F_.noalias() = C_ * C_.transpose();
  eig_small_.compute(F_, Eigen::EigenvaluesOnly);
  const double rel = params_.singular_value_threshold;
  if (!(eig_small_.eigenvalues().minCoeff() > rel * eig_small_.eigenvalues().maxCoeff())) return false;
  if (is_diagonal(K)) {
    if (!(K.diagonal().minCoeff() > 0.0)) return false;
    KinvE_ = K.diagonal().cwiseInverse().asDiagonal() * E_;
  } else {
    llt_K_.compute(K);
    if (llt_K_.info() != Eigen::Success) return false;
    KinvE_ = llt_K_.solve(E_);
  }
  F_.noalias() = E_.transpose() * KinvE_;     // E' K^-1 E = C'C
  eig_small_.compute(F_, Eigen::ComputeEigenvectors);
  const auto& ev = eig_small_.eigenvalues();
  if (!(ev.minCoeff() > 1e-12 * ev.maxCoeff() && ev.minCoeff() > 0.0)) return false;
  // B = 2 zeta E V diag(ev)^-1/2 V' E'.
  C_.noalias() = E_ * eig_small_.eigenvectors();
  for (Eigen::Index i = 0; i < nz; ++i) C_.col(i) /= std::sqrt(std::sqrt(ev[i]));
  B.resize(m, m);
  B.noalias() = (2.0 * params_.zeta) * C_ * C_.transpose();
  symmetrize(B);
  // Intermediate results, as the general path reports them.
  Sinv_.setIdentity(nz, nz);
  llt_S_.solveInPlace(Sinv_);
  ZSinv_.noalias() = Z_ * Sinv_;
  Lambda_inv_.noalias() = ZSinv_ * Z_.transpose();
  Mc_.noalias() = E_ * E_.transpose();
  return true;
}

bool MassDependentDamping::compute(const Eigen::MatrixXd& M, const Eigen::MatrixXd& J_c, const Eigen::MatrixXd& J_e,
                                   const Eigen::MatrixXd& K, Eigen::MatrixXd& B) {
  const Eigen::Index nv = M.rows();
  const Eigen::Index m = J_e.rows();
  if (M.cols() != nv || (J_c.rows() > 0 && J_c.cols() != nv) || J_e.cols() != nv || K.rows() != m ||
      K.cols() != m) {
    throw std::invalid_argument(
        "MassDependentDamping: expected M [nv x nv], J_c [c x nv], J_e [m x nv], K [m x m]");
  }
  if (!M.allFinite() || !J_c.allFinite() || !J_e.allFinite() || !K.allFinite()) return false;
  used_null_space_ = false;
  if (params_.null_space_form && compute_null_space_form(M, J_c, J_e, K, B)) {
    used_null_space_ = true;
    mc_definite_ = false;
    return true;
  }
  const double rel = params_.singular_value_threshold;
  // Eigenvalue functions: pseudo-inverse (relative cut), positive square roots (negatives -> 0).
  auto pinv_f = [rel](double l, double lmax) { return (l > rel * lmax && l > 0.0) ? 1.0 / l : 0.0; };
  // Square roots of a PSD matrix; eigenvalues below 1e-12 lambda_max are the rounding noise of a
  // singular one (sqrt would turn 1e-16 noise into 1e-8 of the result), set to 0.
  auto sqrt_f = [](double l, double lmax) { return l > 1e-12 * lmax ? std::sqrt(l) : 0.0; };
  auto isqrt_f = [](double l, double) { return 1.0 / std::sqrt(l); };

  // (3) Lambda^-1 = M^-1 - M^-1 J_c' (J_c M^-1 J_c')^+ J_c M^-1
  llt_M_.compute(M);
  if (llt_M_.info() != Eigen::Success) return false;
  Minv_.setIdentity(nv, nv);
  llt_M_.solveInPlace(Minv_);
  Lambda_inv_ = Minv_;
  if (J_c.rows() > 0) {
    MinvJcT_.resize(nv, J_c.rows());
    MinvJcT_.noalias() = Minv_ * J_c.transpose();
    G_.resize(J_c.rows(), J_c.rows());
    G_.noalias() = J_c * MinvJcT_;
    // G^+ = G^-1 when a Cholesky factor exists and lambda_min >= 1/trace(G^-1) clears the relative cut
    // (lambda_max <= trace(G)): every eigenvalue is kept, no eigensolver needed. Else the eigen path.
    llt_G_.compute(G_);
    bool inverted = false;
    if (llt_G_.info() == Eigen::Success) {
      Gpinv_.setIdentity(G_.rows(), G_.rows());
      llt_G_.solveInPlace(Gpinv_);
      const double lambda_min_bound = 1.0 / Gpinv_.trace();
      inverted = std::isfinite(lambda_min_bound) && lambda_min_bound > 0.0 && lambda_min_bound > rel * G_.trace();
    }
    if (!inverted) symmetric_function(eig_, G_, pinv_f, tmp_, Gpinv_);
    tmp2_.resize(nv, J_c.rows());
    tmp2_.noalias() = MinvJcT_ * Gpinv_;
    Lambda_inv_.noalias() -= tmp2_ * MinvJcT_.transpose();
  }
  // (4) M_c = (J_e Lambda^-1 J_e')^-1 (pseudo-inverse when singular)
  JeL_.resize(m, nv);
  JeL_.noalias() = J_e * Lambda_inv_;
  P_.resize(m, m);
  P_.noalias() = JeL_ * J_e.transpose();
  symmetrize(P_);
  eig_.compute(P_, Eigen::ComputeEigenvectors);
  const double pmax = eig_.eigenvalues().maxCoeff();
  mc_definite_ = pmax > 0.0 && eig_.eigenvalues().minCoeff() > rel * pmax;
  apply_function(eig_, pinv_f, tmp_, Mc_);
  if (mc_definite_) {
    // Eq. 4-6 literally: L = chol(M_c), W^2 = L^-1 K L^-T, B = 2 zeta L W L'.
    llt_Mc_.compute(Mc_);
    if (llt_Mc_.info() != Eigen::Success) {
      mc_definite_ = false;
    } else {
      L_ = llt_Mc_.matrixL();
      W2_ = K;
      llt_Mc_.matrixL().solveInPlace(W2_);  // L^-1 K
      tmp_ = W2_.transpose();                 // K L^-T
      llt_Mc_.matrixL().solveInPlace(tmp_);   // L^-1 K L^-T
      W2_ = tmp_;
      symmetrize(W2_);
      symmetric_function(eig_, W2_, sqrt_f, tmp_, W_);
      tmp2_.resize(m, m);
      tmp2_.noalias() = L_ * W_;
      B.resize(m, m);
      B.noalias() = (2.0 * params_.zeta) * tmp2_ * L_.transpose();
      symmetrize(B);
      return true;
    }
  }
  // Singular M_c: B = 2 zeta K^1/2 (K^-1/2 M_c K^-1/2)^1/2 K^1/2 (same value as eq. 4-6 when defined).
  if (is_diagonal(K)) {
    if (!(K.diagonal().minCoeff() > 0.0)) return false;
    ks_.setZero(m, m);
    ksi_.setZero(m, m);
    ks_.diagonal() = K.diagonal().cwiseSqrt();
    ksi_.diagonal() = ks_.diagonal().cwiseInverse();
  } else {
    Ksym_ = K;
    symmetrize(Ksym_);
    eig_.compute(Ksym_, Eigen::ComputeEigenvectors);
    if (!(eig_.eigenvalues().minCoeff() > 0.0)) return false;
    apply_function(eig_, sqrt_f, tmp_, ks_);
    apply_function(eig_, isqrt_f, tmp_, ksi_);
  }
  tmp2_.resize(m, m);
  tmp2_.noalias() = ksi_ * Mc_;
  W2_.resize(m, m);
  W2_.noalias() = tmp2_ * ksi_;
  symmetrize(W2_);
  symmetric_function(eig_, W2_, sqrt_f, tmp_, W_);
  tmp2_.resize(m, m);
  tmp2_.noalias() = ks_ * W_;
  B.resize(m, m);
  B.noalias() = (2.0 * params_.zeta) * tmp2_ * ks_;
  symmetrize(B);
  return true;
}

}  // namespace phd::ctrl
