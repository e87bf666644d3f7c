// SPDX-License-Identifier: BSD-3-Clause
#include "controllers/impedance.h"

#include <stdexcept>

namespace phd::ctrl {
namespace {

void require(bool ok, const char* field, const std::string& expected, double value) {
  if (!ok) {
    throw std::invalid_argument(std::string(field) + ": expected " + expected + ", got " + std::to_string(value));
  }
}

bool finite(double x) { return std::isfinite(x); }

}  // namespace

void PdParams::validate() const {
  require(finite(k_Nm_per_rad) && k_Nm_per_rad >= 0.0, "k_Nm_per_rad", "a finite number >= 0", k_Nm_per_rad);
  require(finite(b_Nms_per_rad) && b_Nms_per_rad >= 0.0, "b_Nms_per_rad", "a finite number >= 0", b_Nms_per_rad);
}

void PhdParams::validate() const {
  require(finite(k_Nm_per_rad) && k_Nm_per_rad >= 0.0, "k_Nm_per_rad", "a finite number >= 0", k_Nm_per_rad);
  require(finite(beta) && beta >= 0.0 && beta < 1.0, "beta", "a number in [0, 1)", beta);
  require(finite(n_Nm) && n_Nm >= 0.0, "n_Nm", "a finite number >= 0", n_Nm);
  require(finite(d_rad_s) && d_rad_s >= 0.0, "d_rad_s", "a finite number >= 0", d_rad_s);
}

void HyperbolaParams::validate() const {
  require(finite(k_Nm_per_rad) && k_Nm_per_rad >= 0.0, "k_Nm_per_rad", "a finite number >= 0", k_Nm_per_rad);
  require(finite(beta) && beta >= 0.0 && beta < 1.0, "beta", "a number in [0, 1)", beta);
  require(finite(lambda_Nm2) && lambda_Nm2 >= 0.0, "lambda_Nm2", "a finite number >= 0", lambda_Nm2);
}

void ReidParams::validate() const {
  require(finite(k_Nm_per_rad) && k_Nm_per_rad >= 0.0, "k_Nm_per_rad", "a finite number >= 0", k_Nm_per_rad);
  require(finite(eta) && eta >= 0.0 && eta * M_PI / 2.0 < 1.0, "eta", "a number in [0, 2/pi)", eta);
}

double beta_from_epsilon(double epsilon) {
  require(finite(epsilon) && epsilon > -1.0 && epsilon <= 1.0, "epsilon", "a number in (-1, 1]", epsilon);
  return (1.0 - epsilon) / (1.0 + epsilon);
}

double matched_phd_stiffness(double k_pd_Nm_per_rad, double beta) {
  require(finite(beta) && beta < 1.0, "beta", "a number < 1 for matched stiffness (eq. 26)", beta);
  return k_pd_Nm_per_rad / (1.0 - beta);
}

}  // namespace phd::ctrl
