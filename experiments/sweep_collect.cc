// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/sweep_collect.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <map>
#include <set>

#include "experiments/config.h"
#include "experiments/sweep_spec.h"
#include "physics/errors.h"
#include "physics/input_file.h"
#include "physics/output_file.h"

namespace fs = std::filesystem;

namespace phd::exp {
namespace {

constexpr std::uintmax_t kMaxSummaryBytes = 64 * physics::kMiB;

nlohmann::json read_json(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return nullptr;
  std::string text;
  try {
    text = physics::read_regular_file(p.string(), kMaxSummaryBytes, "summary");
  } catch (const InputError&) {
    return nullptr;
  }
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  return j.is_discarded() ? nlohmann::json(nullptr) : j;
}

// A manifest cell (TOML text) as a table value: a number, an unquoted string, or the text itself.
nlohmann::json axis_value(const std::string& text) {
  double v = 0.0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (!text.empty() && r.ec == std::errc() && r.ptr == text.data() + text.size()) {
    if (text.find_first_of(".eEni") == std::string::npos) {
      std::int64_t i = 0;
      const auto ri = std::from_chars(text.data(), text.data() + text.size(), i);
      if (ri.ec == std::errc() && ri.ptr == text.data() + text.size()) return i;
    }
    return v;
  }
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"' && text.find('\\') == std::string::npos) {
    return text.substr(1, text.size() - 2);
  }
  if (text == "true" || text == "false") return text == "true";
  return text;
}

void flatten(const nlohmann::json& j, const std::string& prefix, std::map<std::string, nlohmann::json>& out) {
  for (const auto& [k, v] : j.items()) {
    if (k.find("wall_clock") != std::string::npos) continue;  // differs between any two runs
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    if (v.is_object()) {
      flatten(v, key, out);
    } else if (v.is_number() || v.is_string() || v.is_boolean() || v.is_null()) {
      out[key] = v;
    } else if (v.is_array() && !v.empty() && std::all_of(v.begin(), v.end(), [](const auto& e) { return e.is_string(); })) {
      std::string joined;  // a list of texts (a case's "warnings") as one cell
      for (const auto& e : v) joined += (joined.empty() ? "" : "; ") + e.get<std::string>();
      out[key] = joined;
    }
  }
}

std::string cell_text(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return v.is_number_unsigned() ? std::to_string(v.get<std::uint64_t>()) : std::to_string(v.get<std::int64_t>());
  if (v.is_number()) return Config::format_number(v.get<double>());
  if (v.is_string()) return csv_field(v.get<std::string>());
  return csv_field(v.dump());
}

}  // namespace

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, any = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      row.push_back(field);
      field.clear();
      any = true;
    } else if (c == '\n') {
      row.push_back(field);
      rows.push_back(row);
      row.clear();
      field.clear();
      any = false;
    } else if (c != '\r') {
      field += c;
      any = true;
    }
  }
  if (any || !field.empty()) {
    row.push_back(field);
    rows.push_back(row);
  }
  return rows;
}

std::size_t SweepTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return i;
  }
  return columns.size();
}

std::string SweepTable::to_csv() const {
  std::string out;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (c) out += ',';
    out += csv_field(columns[c]);
  }
  out += "\n";
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c) out += ',';
      out += cell_text(row[c]);
    }
    out += "\n";
  }
  return out;
}

nlohmann::json SweepTable::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  j["columns"] = columns;
  j["rows"] = nlohmann::json::array();
  for (const auto& row : rows) {
    nlohmann::json o = nlohmann::json::object();
    for (std::size_t c = 0; c < row.size(); ++c) o[columns[c]] = row[c];
    j["rows"].push_back(o);
  }
  return j;
}

SweepTable collect_sweep(const std::string& dir) {
  const fs::path d(dir);
  const fs::path manifest_path = d / "manifest.csv";
  std::error_code ec;
  if (!fs::is_regular_file(manifest_path, ec)) {
    throw InputError(dir + ": not a sweep folder (no manifest.csv); expected the --out folder of `phdlab sweep run`");
  }
  const auto manifest = parse_csv(physics::read_regular_file(manifest_path.string(), kMaxSummaryBytes, "manifest"));
  if (manifest.empty() || manifest[0].size() < 2 || manifest[0][0] != "index" || manifest[0][1] != "run_id") {
    throw InputError(manifest_path.string() + ": expected a sweep manifest (header index,run_id,...)");
  }
  const std::vector<std::string>& header = manifest[0];

  // Each point's status and cases, flattened.
  struct PointRows {
    std::vector<nlohmann::json> axis;
    std::string status, message;
    std::vector<std::map<std::string, nlohmann::json>> cases;
  };
  std::vector<PointRows> points;
  std::set<std::string> scalar_keys;
  for (size_t r = 1; r < manifest.size(); ++r) {
    const auto& m = manifest[r];
    if (m.size() != header.size()) {
      throw InputError(manifest_path.string() + ":" + std::to_string(r + 1) + ": expected " +
                       std::to_string(header.size()) + " fields");
    }
    PointRows p;
    p.axis.push_back(axis_value(m[0]));
    p.axis.push_back(m[1]);
    for (size_t c = 2; c < m.size(); ++c) p.axis.push_back(axis_value(m[c]));
    const fs::path folder = d / "runs" / (m[0] + "-" + m[1]);
    const nlohmann::json status = read_json(folder / "status.json");
    p.status = status.is_object() && status.contains("status") && status["status"].is_string()
                   ? status["status"].get<std::string>() : "pending";
    if (status.is_object() && status.contains("message") && status["message"].is_string()) {
      p.message = status["message"].get<std::string>();
    }
    if (p.status == "ok") {
      const nlohmann::json summary = read_json(folder / "summary.json");
      if (summary.is_object() && summary.contains("cases") && summary["cases"].is_array()) {
        for (const auto& c : summary["cases"]) {
          std::map<std::string, nlohmann::json> flat;
          flatten(c, "", flat);
          for (const auto& [k, v] : flat) {
            if (k != "name" && k != "controller") scalar_keys.insert(k);
          }
          p.cases.push_back(std::move(flat));
        }
      }
    }
    points.push_back(std::move(p));
  }

  SweepTable t;
  t.columns = header;
  for (const char* c : {"status", "message", "case", "controller"}) t.columns.emplace_back(c);
  t.columns.insert(t.columns.end(), scalar_keys.begin(), scalar_keys.end());
  for (const auto& p : points) {
    auto row_of = [&](const std::map<std::string, nlohmann::json>* c) {
      std::vector<nlohmann::json> row = p.axis;
      row.emplace_back(p.status);
      row.emplace_back(p.message);
      auto get = [&](const std::string& k) { return c && c->count(k) ? c->at(k) : nlohmann::json(nullptr); };
      row.push_back(get("name"));
      row.push_back(get("controller"));
      for (const auto& k : scalar_keys) row.push_back(get(k));
      return row;
    };
    if (p.cases.empty()) {
      t.rows.push_back(row_of(nullptr));
    } else {
      for (const auto& c : p.cases) t.rows.push_back(row_of(&c));
    }
  }
  return t;
}

void write_sweep_results(const std::string& dir, const SweepTable& table) {
  write_file_atomically((fs::path(dir) / "results.csv").string(), table.to_csv(), "sweep results");
  write_file_atomically((fs::path(dir) / "results.json").string(), table.to_json().dump(1) + "\n", "sweep results");
}

}  // namespace phd::exp
