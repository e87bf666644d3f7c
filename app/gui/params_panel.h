// SPDX-License-Identifier: BSD-3-Clause
// The parameter panel: every key of the session's key table that the running experiment holds, as a
// widget built from its table entry (slider over the range, applied on release, logarithmic over wide positive ranges,
// and a typed field beside it; a checkbox for bools; a list for choices), grouped by table
// ([controller.phd], [excitation], ...), with the unit and range beside it and the description as
// tooltip. A value goes to Session::set(), which checks it against the table; a refused value
// is never applied and the session's reason stays under the field until the next accepted edit.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "experiments/session.h"

namespace phd::gui {

// One concrete key of the experiment ("controller.phd.beta" for "controller.<name>.beta").
struct ParamField {
  std::string key;
  const exp::KeySpec* spec = nullptr;
  std::string value_text;   // current value, TOML text
  std::string edit;         // the typed field's text
  double drag = 0.0;        // the slider's value while it is dragged (applied on release)
  bool dragging = false;
};

// The concrete keys of `resolved_toml` that `table` describes, in table order, <name> segments
// expanded by the names the file has.
std::vector<ParamField> param_fields(const exp::KeyTable& table, const std::string& resolved_toml);

class ParamsPanel {
 public:
  // Re-reads the values (after open, reset or any set()).
  void refresh(const exp::Session& session);
  // Draws the panel inside the current ImGui window; returns true when a value was applied.
  bool draw(exp::Session& session);
  // Sets a key as the panel does (the script's `set` step): "" when applied, else the reason.
  std::string apply(exp::Session& session, const std::string& key, const std::string& value);
  const std::map<std::string, std::string>& refused() const { return refused_; }
  const std::string& resolved_toml() const { return resolved_; }

 private:
  bool draw_field(exp::Session& session, ParamField& f);
  std::vector<ParamField> fields_;
  std::map<std::string, std::string> refused_;   // key -> the session's reason
  std::string resolved_;
};

}  // namespace phd::gui
