// SPDX-License-Identifier: BSD-3-Clause
// The impedance law of each case of a session as the damping panel needs it: the controller's
// stiffness k (for eq. 14's zeta = E / (2 pi k q_m^2)) and the model's damping ratio to compare with,
// beta/pi for PHD and b/(2 sqrt(kJ)) for PD. Read from the session's resolved experiment and, where
// the session publishes them, its case parameters (Session::case_parameter: zeta_model, k_Nm_per_rad,
// b_Nms_per_rad, beta, J_kgm2) or else its channels of the same names (the latest tick).
#pragma once

#include <limits>
#include <string>

#include "experiments/session.h"

namespace phd::gui {

struct CaseLaw {
  std::string controller;   // the [controller.<name>] table of the case, "" when not found
  std::string law;          // "phd", "pd" or that table's law/type key
  double k_Nm_per_rad = std::numeric_limits<double>::quiet_NaN();
  double zeta_model = std::numeric_limits<double>::quiet_NaN();  // NaN when not known
  std::string model_text;   // "beta/pi", "b/(2 sqrt(kJ))", "" when not known
};

// resolved_toml: session.resolved_toml() (parsed here; pass the cached text).
CaseLaw case_law(const exp::Session& session, const std::string& resolved_toml, int c);

}  // namespace phd::gui
