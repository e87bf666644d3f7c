// SPDX-License-Identifier: BSD-3-Clause
// Mass-dependent damping matrix, paper eq. 3-6: a damping B that gives the damping ratio zeta in
// every mode of the contact-constrained system M_c xdd + B xd + K x = 0 (x = J_e q):
//
//   Lambda^-1 = M^-1 - M^-1 J_c' (J_c M^-1 J_c')^+ J_c M^-1     contact-constrained inverse inertia (3)
//   M_c = (J_e Lambda^-1 J_e')^-1 = L L'                        (Cholesky)                          (4)
//   W^2 = L^-1 K L^-T,   W its symmetric positive square root                                      (5)
//   B = 2 L zeta W L'                                                                               (6)
//
// (.)^+ is a truncated pseudo-inverse: DRACO's toe+heel point contacts give a 12-row J_c of rank 10.
// In the whole-body controller J_e = [0_{n x 6}  I_n] (joint space), so B [n x n] damps joint
// velocity errors: tau_LL = K dq + B dqd replaces the PD damping at the low level (wbc_laws.h).
// With both feet on the ground the joints keep only nv - rank(J_c) free directions, so
// J_e Lambda^-1 J_e' is singular; then M_c is its pseudo-inverse (zero inertia, hence zero damping,
// along joint motions the contacts forbid) and eq. 4-6 are evaluated in the equivalent form that
// needs no L^-1:  B = 2 zeta K^1/2 (K^-1/2 M_c K^-1/2)^1/2 K^1/2  (L W L' is the matrix geometric
// mean of M_c and K for any factor L; identical to eq. 4-6 whenever M_c is positive definite).
// B is symmetric positive semi-definite (definite when M_c is). 1-DoF check: B = 2 zeta sqrt(k m).
//
// Null-space form (null_space_form, default on), used when the contacts leave fewer free directions
// n_z = nv - rank(J_c) than task rows m: with Z any basis of null(J_c) ([I; -J_j^-1 J_f] from the joint
// columns when they are regular and well conditioned, else orthonormal from a rank-revealing QR),
//   Lambda^-1 = Z (Z' M Z)^-1 Z',   M_c = (J_e Lambda^-1 J_e')^+ = E E',  E = Z_e (Z_e' Z_e)^-1 L_s,
//   Z_e = J_e Z,  Z' M Z = L_s L_s',   B = 2 zeta E (E' K^-1 E)^-1/2 E'
// (both invariant under Z -> Z T; the geometric mean above through an n_z x n_z eigenproblem instead
// of three m x m ones). Identical to the general path in exact arithmetic; taken only when the two
// make the same decisions: the rank of J_c is the one the general path keeps in (J_c M^-1 J_c')^+ (all
// eigenvalues above its cut, or the others numerically zero), Z_e has full column rank, and every
// nonzero eigenvalue clears the cuts the general path applies; else the general path runs.
#pragma once

#include <Eigen/Dense>


namespace phd::ctrl {

struct MassDependentDampingParams {
  double zeta = 0.7;                       // damping ratio, > 0
  double singular_value_threshold = 1e-6;  // pseudo-inverses of eq. 3 and 4 (relative to the largest
                                           // singular value), in [0, 1)
  bool null_space_form = true;             // see the header comment (same B, faster)
  void validate() const;                   // std::invalid_argument naming the field
};

class MassDependentDamping {
 public:
  explicit MassDependentDamping(const MassDependentDampingParams& params = {});
  // M [nv x nv] SPD, J_c [c x nv] (c = 0 allowed), J_e [m x nv], K [m x m] symmetric positive
  // definite. Writes B [m x m]. Returns false (B untouched) if M or K is not positive definite or a
  // value is not finite; throws std::invalid_argument on inconsistent sizes.
  bool compute(const Eigen::MatrixXd& M, const Eigen::MatrixXd& J_c, const Eigen::MatrixXd& J_e,
               const Eigen::MatrixXd& K, Eigen::MatrixXd& B);
  // Intermediate results of the last compute() (formed on the first request after a null-space-form
  // compute(), not in every tick: that request allocates, and concurrent requests on one object race);
  // empty after a compute() that returned false.
  const Eigen::MatrixXd& constrained_inverse_inertia() const;  // Lambda^-1 [nv x nv]
  const Eigen::MatrixXd& task_inertia() const;                 // M_c [m x m]
  bool task_inertia_was_definite() const { return mc_definite_; }  // eq. 4-6 literally (Cholesky)
  bool used_null_space_form() const { return used_null_space_; }
  // Which basis of null(J_c) the last null-space form used (see null_space_basis in the .cc).
  enum class Basis { None, JointBlock, Orthonormal };
  Basis null_space_basis_used() const { return used_null_space_ ? basis_ : Basis::None; }
  const MassDependentDampingParams& params() const { return params_; }

 private:
  MassDependentDampingParams params_;
  Eigen::LLT<Eigen::MatrixXd> llt_M_, llt_G_, llt_Mc_;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig_;
  Eigen::MatrixXd Minv_, MinvJcT_, G_, Gpinv_, JeL_, P_, L_, W2_, W_, ks_, ksi_, Ksym_, tmp_, tmp2_;
  mutable Eigen::MatrixXd Lambda_inv_, Mc_;  // diagnostics (formed on request after the null-space form)
  bool mc_definite_ = false;
  bool used_null_space_ = false;
  // Null-space form workspace.
  bool compute_null_space_form(const Eigen::MatrixXd& M, const Eigen::MatrixXd& J_c, const Eigen::MatrixXd& J_e,
                               const Eigen::MatrixXd& K, Eigen::MatrixXd& B);
  Eigen::Index contact_rank(const Eigen::MatrixXd& M, const Eigen::MatrixXd& J_c);
  bool null_space_basis(const Eigen::MatrixXd& J_c, Eigen::Index rank);  // Z_ and basis_
  void form_diagnostics() const;
  bool compute_any(const Eigen::MatrixXd& M, const Eigen::MatrixXd& J_c, const Eigen::MatrixXd& J_e,
                   const Eigen::MatrixXd& K, Eigen::MatrixXd& B);  // null-space form, else the general path
  Basis basis_ = Basis::None;
  bool k_diagonal_ = false;  // K of the last compute() is diagonal (else llt_K_ holds its factor)
  mutable bool diagnostics_pending_ = false;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr_;
  Eigen::LLT<Eigen::MatrixXd> llt_K_;
  Eigen::MatrixXd lu_;  // [c x c] J_c's last c columns, then their LU factors
  Eigen::MatrixXd JcT_, MZ_, Z_, S_, Ls_, Lsi_, Sinv_, Ze_, F_, Lf_, Finv_, T_, E_, KinvE_, C_, LM_, Wc_, Gc_, LG_;
  mutable Eigen::MatrixXd ZSinv_;
  Eigen::VectorXd hh_work_;  // Householder workspace
  // The null-space eigenproblems (n_z x n_z) in inline storage: Eigen's dynamic-size solver allocates a
  // Householder workspace on every call. Larger n_z takes the general path.
  static constexpr int kMaxNullity = 32;
  using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxNullity, kMaxNullity>;
  Eigen::SelfAdjointEigenSolver<SmallMatrix> eig_small_;
};

}  // namespace phd::ctrl
