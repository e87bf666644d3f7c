// SPDX-License-Identifier: BSD-3-Clause
#include "controllers/joint_impedance.h"

#include <cmath>

namespace phd::ctrl {

const char* to_string(ImpedanceType type) {
  switch (type) {
    case ImpedanceType::Pd: return "pd";
    case ImpedanceType::Phd: return "phd";
    case ImpedanceType::Hyperbola: return "hyperbola";
    case ImpedanceType::Reid: return "reid";
  }
  return "?";
}

double JointImpedance::stiffness_Nm_per_rad() const {
  switch (type) {
    case ImpedanceType::Pd: return pd.k_Nm_per_rad;
    case ImpedanceType::Phd: return phd.k_Nm_per_rad;
    case ImpedanceType::Hyperbola: return hyperbola.k_Nm_per_rad;
    case ImpedanceType::Reid: return reid.k_Nm_per_rad;
  }
  return 0.0;
}

double JointImpedance::nominal_zeta(double inertia_kgm2) const {
  switch (type) {
    case ImpedanceType::Pd: return pd.b_Nms_per_rad / (2.0 * std::sqrt(pd.k_Nm_per_rad * inertia_kgm2));
    case ImpedanceType::Phd: return phd.beta / M_PI;
    case ImpedanceType::Hyperbola: return hyperbola.beta / M_PI;
    case ImpedanceType::Reid: return reid.eta / 2.0;
  }
  return 0.0;
}

void JointImpedance::validate() const {
  switch (type) {
    case ImpedanceType::Pd: pd.validate(); break;
    case ImpedanceType::Phd: phd.validate(); break;
    case ImpedanceType::Hyperbola: hyperbola.validate(); break;
    case ImpedanceType::Reid: reid.validate(); break;
  }
}

}  // namespace phd::ctrl
