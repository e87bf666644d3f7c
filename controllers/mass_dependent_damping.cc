// SPDX-License-Identifier: BSD-3-Clause
#include "controllers/mass_dependent_damping.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "controllers/small_dense.h"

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

// The general path's rank decision on eq. 3's pseudo-inverse, made here so that the null-space form is
// only taken when it agrees with it: G = J_c M^-1 J_c' (through M = L_M L_M': W = L_M^-1 J_c', G = W'W)
// either passes the general path's Cholesky test (1/tr(G^-1) > rel tr(G): every eigenvalue is kept,
// rank c), or its eigenvalues split into kept ones (> rel max) and numerically zero ones (< 1e-12 max)
// with none in between. Returns the rank, or -1 (M not positive definite, or no clear decision).
Eigen::Index MassDependentDamping::contact_rank(const Eigen::MatrixXd& M, const Eigen::MatrixXd& J_c) {
  const Eigen::Index c = J_c.rows();
  if (c > kMaxNullity) return -1;  // (G's eigenvalues go through the same inline-storage solver)
  if (!cholesky_lower(M, LM_)) return -1;
  Wc_ = J_c.transpose();
  lower_solve_in_place(LM_, Wc_);             // W = L_M^-1 J_c'
  Gc_.setZero(c, c);
  gram_tn_add(Gc_, Wc_);                      // G = W'W = J_c M^-1 J_c'
  const double rel = params_.singular_value_threshold;
  if (cholesky_lower(Gc_, LG_)) {
    invert_lower_in_place(LG_);
    const double lambda_min_bound = 1.0 / LG_.squaredNorm();  // tr(G^-1) = |L_G^-1|_F^2
    if (std::isfinite(lambda_min_bound) && lambda_min_bound > 0.0 && lambda_min_bound > rel * Gc_.trace()) return c;
  }
  eig_small_.compute(Gc_, Eigen::EigenvaluesOnly);
  const auto& ev = eig_small_.eigenvalues();
  const double lmax = ev.maxCoeff();
  if (!(lmax > 0.0)) return -1;
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < c; ++i) {
    if (ev[i] > rel * lmax && ev[i] > 0.0) {
      ++r;
    } else if (!(std::abs(ev[i]) < 1e-12 * lmax)) {
      return -1;  // between the cut and numerical zero: leave it to the general path
    }
  }
  return r;
}

// Basis Z [nv x nz] of null(J_c) for a contact rank r. When r = c < nv, Z = [I; Y], Y = -J_j^-1 J_f with
// J_c = [J_f J_j] (its last c columns are the joints' for a floating base in contact, e.g. DRACO's two
// 5-joint legs under two line feet): one small LU, no orthogonal factorisation. It is kept only when
// |Y|_F^2 <= 1e4, i.e. cond(Z) <= ~100 (Z's columns have norms >= 1), so that S = Z'MZ loses at most
// four digits more than with an orthonormal basis; a nearly singular leg has a large Y. Otherwise an
// orthonormal basis from a rank-revealing QR of J_c', whose |R_ii| must show the same rank (above
// 1e-6 |R_00| for i < r, below 1e-12 |R_00| after). False when neither applies.
bool MassDependentDamping::null_space_basis(const Eigen::MatrixXd& J_c, Eigen::Index r) {
  const Eigen::Index nv = J_c.cols(), c = J_c.rows();
  if (r == c && c < nv) {
    const Eigen::Index nf = nv - c;
    lu_ = J_c.rightCols(c);
    Z_.resize(nv, nf);
    Z_.topRows(nf).setIdentity();
    Z_.bottomRows(c) = -J_c.leftCols(nf);
    if (lu_solve(lu_, Z_.bottomRows(c), 1e-12) && Z_.bottomRows(c).squaredNorm() <= 1e4) {
      basis_ = Basis::JointBlock;
      return true;
    }
  }
  JcT_ = J_c.transpose();
  qr_.compute(JcT_);
  const Eigen::Index k = std::min(nv, c);
  const double r00 = std::abs(qr_.matrixQR()(0, 0));
  if (!(r00 > 0.0)) return false;
  for (Eigen::Index i = 0; i < k; ++i) {
    const double rii = std::abs(qr_.matrixQR()(i, i));
    if (i < r ? !(rii > 1e-6 * r00) : !(rii < 1e-12 * r00)) return false;
  }
  const Eigen::Index nz = nv - r;
  if (nz <= 0) return false;
  Z_.setZero(nv, nz);                         // Q [0; I] = Q's last nz columns: an orthonormal
  Z_.bottomRows(nz).setIdentity();            // basis of null(J_c), [nv x nz]
  qr_.householderQ().applyThisOnTheLeft(Z_, hh_work_);  // (applyOnTheLeft would allocate its workspace)
  basis_ = Basis::Orthonormal;
  return true;
}

bool MassDependentDamping::compute_null_space_form(const Eigen::MatrixXd& M, const Eigen::MatrixXd& J_c,
                                                   const Eigen::MatrixXd& J_e, const Eigen::MatrixXd& K,
                                                   Eigen::MatrixXd& B) {
  const Eigen::Index nv = M.rows(), m = J_e.rows(), c = J_c.rows();
  if (c == 0 || m == 0) return false;
  const Eigen::Index r = contact_rank(M, J_c);
  if (r < 0 || nv - r >= m || nv - r > kMaxNullity) return false;
  if (!null_space_basis(J_c, r)) return false;
  const Eigen::Index nz = Z_.cols();  // nv - r, checked above
  // Any basis of null(J_c) gives the same Lambda^-1 = Z (Z' M Z)^-1 Z' and M_c (Z -> Z T leaves both
  // unchanged), so the two bases agree to rounding.
  MZ_.setZero(nv, nz);
  mul_add(MZ_, M, Z_);
  S_.setZero(nz, nz);
  mul_tn_add(S_, Z_, MZ_);                    // S = Z' M Z = L_s L_s'
  if (!cholesky_lower(S_, Ls_)) return false;
  Lsi_ = Ls_;
  invert_lower_in_place(Lsi_);
  Sinv_.setZero(nz, nz);
  gram_tn_add(Sinv_, Lsi_);                   // S^-1 = L_s^-T L_s^-1
  Ze_.setZero(m, nz);
  mul_add(Ze_, J_e, Z_);                      // Z_e = J_e Z [m x nz]
  F_.setZero(nz, nz);
  mul_tn_add(F_, Ze_, Ze_);                   // Z_e' Z_e
  if (!spd_inverse(F_, Lf_, Finv_)) return false;
  // The general path's cut on P = J_e Lambda^-1 J_e': its nonzero eigenvalues are those of
  // X = L_s^-1 F L_s^-T, all above rel * max. Sufficient: lambda_min(X) >= 1/tr(X^-1) =
  // 1/tr(S F^-1) and lambda_max(X) <= tr(X) = tr(F S^-1); only when that bound fails are X's
  // eigenvalues computed.
  const double rel = params_.singular_value_threshold;
  const double tr_x = F_.cwiseProduct(Sinv_).sum(), tr_xinv = S_.cwiseProduct(Finv_).sum();
  if (!(1.0 / tr_xinv > rel * tr_x && tr_x > 0.0)) {
    C_.setZero(nz, nz);
    mul_nt_add(C_, F_, Lsi_);                 // F L_s^-T
    tmp_.setZero(nz, nz);
    mul_add(tmp_, Lsi_, C_);                  // X = L_s^-1 F L_s^-T
    symmetrize(tmp_);
    eig_small_.compute(tmp_, Eigen::EigenvaluesOnly);
    if (!(eig_small_.eigenvalues().minCoeff() > rel * eig_small_.eigenvalues().maxCoeff())) return false;
  }
  // E = Z_e (Z_e' Z_e)^-1 L_s, so that E E' = Z_e F^-1 S F^-1 Z_e' = (J_e Lambda^-1 J_e')^+ = M_c.
  T_.setZero(nz, nz);
  mul_add(T_, Finv_, Ls_);
  E_.setZero(m, nz);
  mul_add(E_, Ze_, T_);
  if (k_diagonal_) {
    KinvE_ = K.diagonal().cwiseInverse().asDiagonal() * E_;
  } else {
    KinvE_ = llt_K_.solve(E_);  // (K's factor from compute())
  }
  F_.setZero(nz, nz);
  mul_tn_add(F_, E_, KinvE_);                 // E' K^-1 E
  symmetrize(F_);
  eig_small_.compute(F_, Eigen::ComputeEigenvectors);
  const auto& ev = eig_small_.eigenvalues();
  if (!(ev.minCoeff() > 1e-12 * ev.maxCoeff() && ev.minCoeff() > 0.0)) return false;
  // B = 2 zeta E V diag(ev)^-1/2 V' E'.
  C_.setZero(m, nz);
  mul_add(C_, E_, eig_small_.eigenvectors());
  for (Eigen::Index i = 0; i < nz; ++i) C_.col(i) /= std::sqrt(std::sqrt(ev[i]));
  B.setZero(m, m);
  mul_nt_add(B, C_, C_, 2.0 * params_.zeta);
  symmetrize(B);
  diagnostics_pending_ = true;  // Lambda^-1 = Z S^-1 Z' and M_c = E E', formed when asked for
  return true;
}

void MassDependentDamping::form_diagnostics() const {
  if (!diagnostics_pending_) return;
  ZSinv_.setZero(Z_.rows(), Z_.cols());
  mul_add(ZSinv_, Z_, Sinv_);
  Lambda_inv_.setZero(Z_.rows(), Z_.rows());
  mul_nt_add(Lambda_inv_, ZSinv_, Z_);
  Mc_.setZero(E_.rows(), E_.rows());
  mul_nt_add(Mc_, E_, E_);
  diagnostics_pending_ = false;
}

const Eigen::MatrixXd& MassDependentDamping::constrained_inverse_inertia() const {
  form_diagnostics();
  return Lambda_inv_;
}

const Eigen::MatrixXd& MassDependentDamping::task_inertia() const {
  form_diagnostics();
  return Mc_;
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
  diagnostics_pending_ = false;  // set again only by a successful null-space form
  used_null_space_ = false;
  // K must be positive definite on every path (the eigenvalue functions below would silently clip a
  // negative eigenvalue to a zero damping); a full K keeps its factor for the null-space form.
  k_diagonal_ = is_diagonal(K);
  bool k_definite = K.allFinite();
  if (k_definite && k_diagonal_) {
    k_definite = m == 0 || K.diagonal().minCoeff() > 0.0;
  } else if (k_definite) {
    llt_K_.compute(K);
    k_definite = llt_K_.info() == Eigen::Success;
  }
  if (!M.allFinite() || !J_c.allFinite() || !J_e.allFinite() || !k_definite || !compute_any(M, J_c, J_e, K, B)) {
    // Nothing of a failed attempt is reported as an intermediate result.
    mc_definite_ = false;
    Lambda_inv_.resize(0, 0);
    Mc_.resize(0, 0);
    return false;
  }
  return true;
}

bool MassDependentDamping::compute_any(const Eigen::MatrixXd& M, const Eigen::MatrixXd& J_c,
                                       const Eigen::MatrixXd& J_e, const Eigen::MatrixXd& K, Eigen::MatrixXd& B) {
  const Eigen::Index nv = M.rows();
  const Eigen::Index m = J_e.rows();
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
  if (k_diagonal_) {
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
