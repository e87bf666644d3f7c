// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/params_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <toml++/toml.h>

#include "physics/errors.h"

namespace phd::gui {
namespace {

using exp::KeyType;

std::vector<std::string> split(const std::string& key) {
  std::vector<std::string> out;
  std::string part;
  std::istringstream in(key);
  while (std::getline(in, part, '.')) out.push_back(part);
  return out;
}

std::string node_text(const toml::node& n) {
  if (const auto s = n.value_exact<std::string>()) return *s;  // bare, as --set takes words
  if (const auto d = n.value_exact<double>()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", *d);
    return buf;
  }
  if (const auto i = n.value_exact<std::int64_t>()) return std::to_string(*i);
  if (const auto b = n.value_exact<bool>()) return *b ? "true" : "false";
  std::ostringstream os;
  os << toml::toml_formatter(n, toml::format_flags::none);
  return os.str();
}

// Walks the pattern's segments through the document, expanding "<name>" by every table name there.
void expand(const toml::table& at, const std::vector<std::string>& segs, std::size_t i, const std::string& prefix,
            const exp::KeySpec& spec, std::vector<ParamField>& out) {
  const std::string& seg = segs[i];
  auto visit = [&](const std::string& name, const toml::node& node) {
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    if (i + 1 == segs.size()) {
      if (!node.is_table()) out.push_back({key, &spec, node_text(node), node_text(node)});
    } else if (const toml::table* t = node.as_table()) {
      expand(*t, segs, i + 1, key, spec, out);
    }
  };
  if (seg == "<name>") {
    for (const auto& [k, node] : at) visit(std::string(k.str()), node);
  } else if (const toml::node* node = at.get(seg)) {
    visit(seg, *node);
  }
}

bool editable(KeyType t) { return t != KeyType::kString && t != KeyType::kName; }

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

std::vector<ParamField> param_fields(const exp::KeyTable& table, const std::string& resolved_toml) {
  std::vector<ParamField> out;
  toml::table doc;
  try {
    doc = toml::parse(resolved_toml);
  } catch (const toml::parse_error&) {
    return out;
  }
  for (const exp::KeySpec& spec : table.keys()) {
    // Top-level keys (name, kind, seed) identify the run rather than tune it: not in the panel.
    if (editable(spec.type) && spec.key.find('.') != std::string::npos) expand(doc, split(spec.key), 0, "", spec, out);
  }
  // One group per table ([controller.phd], ...), in the order the groups first appear.
  auto group = [](const ParamField& f) { return f.key.find('.') == std::string::npos ? std::string() : f.key.substr(0, f.key.rfind('.')); };
  std::vector<std::string> order;
  for (const ParamField& f : out)
    if (std::find(order.begin(), order.end(), group(f)) == order.end()) order.push_back(group(f));
  std::stable_sort(out.begin(), out.end(), [&](const ParamField& a, const ParamField& b) {
    return std::find(order.begin(), order.end(), group(a)) < std::find(order.begin(), order.end(), group(b));
  });
  return out;
}

void ParamsPanel::refresh(const exp::Session& session) {
  resolved_ = session.resolved_toml();
  fields_ = param_fields(session.keys(), resolved_);
}

std::string ParamsPanel::apply(exp::Session& session, const std::string& key, const std::string& value) {
  try {
    session.set(key, value);
  } catch (const InputError& e) {
    refused_[key] = e.what();
    return e.what();
  }
  refused_.erase(key);
  refresh(session);
  return "";
}

bool ParamsPanel::draw_field(exp::Session& session, ParamField& f) {
  const exp::KeySpec& s = *f.spec;
  const std::string label = f.key.substr(f.key.rfind('.') + 1);
  ImGui::PushID(f.key.c_str());
  bool applied = false;
  std::string request;  // a value to set, as TOML text
  const bool bounded = std::isfinite(s.min) && std::isfinite(s.max);
  if (s.type == KeyType::kBool) {
    bool v = f.value_text == "true";
    if (ImGui::Checkbox(label.c_str(), &v)) request = v ? "true" : "false";
  } else if (s.type == KeyType::kChoice) {
    if (ImGui::BeginCombo(label.c_str(), f.value_text.c_str())) {
      for (const std::string& c : s.choices)
        if (ImGui::Selectable(c.c_str(), c == f.value_text)) request = c;
      ImGui::EndCombo();
    }
  } else {
    const float full = ImGui::GetContentRegionAvail().x;
    double v = 0.0;
    const bool numeric = (s.type == KeyType::kNumber || s.type == KeyType::kNumberOrChoice) &&
                         std::sscanf(f.value_text.c_str(), "%lf", &v) == 1 && bounded;
    if (numeric) {
      // Slider over the table's range (logarithmic over a wide positive one), typed field beside it.
      ImGui::SetNextItemWidth(full * 0.42f);
      double lo = s.min, hi = s.max;
      ImGuiSliderFlags flags = ImGuiSliderFlags_AlwaysClamp | ImGuiSliderFlags_NoInput;
      if (lo >= 0.0 && hi / std::max(lo, 1e-300) > 100.0) {
        flags |= ImGuiSliderFlags_Logarithmic;
        if (lo == 0.0) lo = std::min(hi * 1e-6, std::max(v, 1e-12));
      }
      // Applied on release: a set() can rebuild the cases (a key that shapes them, or any key at t = 0).
      double shown = f.dragging ? f.drag : v;
      ImGui::SliderScalar("##slider", ImGuiDataType_Double, &shown, &lo, &hi, "%.4g", flags);
      f.dragging = ImGui::IsItemActive();
      f.drag = shown;
      if (ImGui::IsItemDeactivatedAfterEdit()) request = number_text(shown);
      ImGui::SameLine();
    }
    ImGui::SetNextItemWidth(numeric ? full * 0.2f : full * 0.62f);
    if (ImGui::InputText("##typed", &f.edit, ImGuiInputTextFlags_EnterReturnsTrue)) request = f.edit;
    if (!ImGui::IsItemActive() && request.empty() && !refused_.count(f.key)) f.edit = f.value_text;
    ImGui::SameLine();
    ImGui::TextUnformatted(label.c_str());
  }
  if (ImGui::IsItemHovered() || ImGui::IsItemActive()) {
    ImGui::SetTooltip("%s\n%s %s%s%s", f.key.c_str(), s.description.c_str(), s.range_text().c_str(),
                      s.unit.empty() ? "" : " ", s.unit.c_str());
  }
  if (!s.unit.empty()) {
    ImGui::SameLine();
    ImGui::TextDisabled("%s", s.unit.c_str());
  }
  if (!request.empty()) applied = apply(session, f.key, request).empty();
  if (const auto it = refused_.find(f.key); it != refused_.end()) {
    ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(200, 30, 30, 255));
    ImGui::TextWrapped("refused: %s", it->second.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::PopID();
  return applied;
}

bool ParamsPanel::draw(exp::Session& session) {
  bool applied = false;
  std::string group;
  bool open = false;
  // fields_ may be rebuilt by an applied set(); iterate over a copy of the keys' order.
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    const std::string& key = fields_[i].key;
    const std::string g = key.find('.') == std::string::npos ? "(top)" : key.substr(0, key.rfind('.'));
    if (g != group) {
      group = g;
      open = ImGui::CollapsingHeader(g.c_str(), g.rfind("controller", 0) == 0 ? ImGuiTreeNodeFlags_DefaultOpen : 0);
    }
    if (!open) continue;
    ParamField f = fields_[i];
    const bool did = draw_field(session, f);
    applied |= did;
    if (did) break;               // fields_ was rebuilt; draw the rest next frame
    fields_[i] = f;
  }
  return applied;
}

}  // namespace phd::gui
