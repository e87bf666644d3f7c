// SPDX-License-Identifier: BSD-3-Clause
// One joint impedance law chosen at run time (PD, PHD, hyperbola or Reid), for plumbing that picks the
// law from an experiment file. The laws themselves are in impedance.h.
#pragma once

#include <string>

#include "controllers/impedance.h"

namespace phd::ctrl {

enum class ImpedanceType { Pd, Phd, Hyperbola, Reid };
const char* to_string(ImpedanceType type);

struct JointImpedance {
  ImpedanceType type = ImpedanceType::Pd;
  PdParams pd;
  PhdParams phd;
  HyperbolaParams hyperbola;
  ReidParams reid;

  ImpedanceTorque torque(double dq_rad, double dqd_rad_s) const {
    switch (type) {
      case ImpedanceType::Pd: return pd_torque(pd, dq_rad, dqd_rad_s);
      case ImpedanceType::Phd: return phd_torque(phd, dq_rad, dqd_rad_s);
      case ImpedanceType::Hyperbola: return hyperbola_torque(hyperbola, dq_rad, dqd_rad_s);
      case ImpedanceType::Reid: return reid_torque(reid, dq_rad, dqd_rad_s);
    }
    return {};
  }
  double stiffness_Nm_per_rad() const;   // k of the active law
  // Damping ratio the law is designed for on inertia J [kg m^2]: b/(2 sqrt(kJ)) for PD, beta/pi for PHD
  // and the hyperbola (lambda = 0), eta/2 for Reid.
  double nominal_zeta(double inertia_kgm2) const;
  void validate() const;                 // validates the active law's parameters
};

}  // namespace phd::ctrl
