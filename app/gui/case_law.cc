// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/case_law.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <toml++/toml.h>

namespace phd::gui {
namespace {

double channel_or_nan(const exp::Session& s, int c, const std::string& name) {
  const auto& names = s.channels();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) return std::numeric_limits<double>::quiet_NaN();
  return s.sample(c)[static_cast<std::size_t>(it - names.begin())];
}

// The controller table whose name starts the case name ("phd_m0.66kg" -> "phd"), the longest such.
std::string controller_of(const toml::table* controllers, const std::string& case_name) {
  std::string best;
  if (controllers == nullptr) return best;
  for (const auto& [key, node] : *controllers) {
    const std::string name(key.str());
    if (!node.is_table() || name.size() <= best.size() || case_name.compare(0, name.size(), name) != 0) continue;
    if (case_name.size() == name.size() || case_name[name.size()] == '_' || case_name[name.size()] == '-') best = name;
  }
  return best;
}

}  // namespace

CaseLaw case_law(const exp::Session& session, const std::string& resolved_toml, int c) {
  CaseLaw out;
  toml::table doc;
  try {
    doc = toml::parse(resolved_toml);
  } catch (const toml::parse_error&) {
    return out;
  }
  out.controller = controller_of(doc["controller"].as_table(), session.case_name(c));
  const toml::node_view<toml::node> law = doc["controller"][out.controller];
  out.law = law["law"].value_or(law["type"].value_or(out.controller));
  out.k_Nm_per_rad = session.case_parameter(c, "k_Nm_per_rad");
  if (!std::isfinite(out.k_Nm_per_rad)) out.k_Nm_per_rad = channel_or_nan(session, c, "k_Nm_per_rad");
  if (!std::isfinite(out.k_Nm_per_rad)) out.k_Nm_per_rad = law["k"].value_or(std::numeric_limits<double>::quiet_NaN());
  // The session's own figure first: it knows the law in force (a matched b, the present inertia).
  const double published = session.case_parameter(c, "zeta_model");
  if (std::isfinite(published)) {
    out.zeta_model = published;
    const bool pd = std::isfinite(session.case_parameter(c, "b_Nms_per_rad"));
    out.model_text = pd ? "b/(2 sqrt(kJ))" : std::isfinite(session.case_parameter(c, "beta")) ? "beta/pi" : "nominal";
    return out;
  }
  if (const auto beta = law["beta"].value<double>()) {
    out.zeta_model = *beta / std::numbers::pi;
    out.model_text = "beta/pi";
    return out;
  }
  double b = session.case_parameter(c, "b_Nms_per_rad");
  if (!std::isfinite(b)) b = channel_or_nan(session, c, "b_Nms_per_rad");
  if (!std::isfinite(b)) b = law["b"].value_or(std::numeric_limits<double>::quiet_NaN());
  double J = session.case_parameter(c, "J_kgm2");
  if (!std::isfinite(J)) J = channel_or_nan(session, c, "J_kgm2");
  if (std::isfinite(b) && std::isfinite(J) && J > 0.0 && out.k_Nm_per_rad > 0.0) {
    out.zeta_model = b / (2.0 * std::sqrt(out.k_Nm_per_rad * J));
    out.model_text = "b/(2 sqrt(kJ))";
  }
  return out;
}

}  // namespace phd::gui
