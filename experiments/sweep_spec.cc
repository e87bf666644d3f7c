// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/sweep_spec.h"

#include <cmath>
#include <stdexcept>
#include <filesystem>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "experiments/config.h"
#include "experiments/experiment.h"
#include "experiments/parallel.h"
#include "physics/errors.h"
#include "physics/input_file.h"
#include "physics/output_file.h"

namespace fs = std::filesystem;

namespace phd::exp {
namespace {

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A number as TOML text that reads back as the same float: shortest round trip, with a '.' or exponent.
std::string number_text(double v) {
  std::string t = Config::format_number(v);
  if (t.find_first_of(".eEni") == std::string::npos) t += ".0";
  return t;
}

// The TOML text of one value ("0.5", "[0.2]", "\"pd\"").
std::string node_text(const toml::node& n) {
  toml::table holder;
  n.visit([&](auto&& v) { holder.insert_or_assign("v", v); });
  std::string t = Config::to_toml(holder);  // "v = <text>\n"
  t = t.substr(4);
  while (!t.empty() && t.back() == '\n') t.pop_back();
  return t;
}

std::string describe(const toml::node& n) {
  if (n.is_table()) return "a table";
  return node_text(n);
}

// Reads the sweep file's own keys with one-line errors naming the file and the key.
class SweepReader {
 public:
  SweepReader(std::string path, toml::table table) : path_(std::move(path)), table_(std::move(table)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& expected, const toml::node* got = nullptr) const {
    throw InputError(path_ + ": key '" + key + "': expected " + expected + (got ? ", got " + describe(*got) : ""));
  }
  [[noreturn]] void fail_plain(const std::string& key, const std::string& what) const {
    throw InputError(path_ + ": key '" + key + "': " + what);
  }

  void check_known(const toml::table& t, const std::string& prefix, const std::set<std::string>& allowed) const {
    for (const auto& [k, v] : t) {
      if (!allowed.count(std::string(k.str()))) {
        throw InputError(path_ + ": unknown key '" + prefix + std::string(k.str()) + "' (expected one of " + join(allowed) + ")");
      }
    }
  }

  std::string text(const toml::table& t, const std::string& prefix, const std::string& k,
                   std::optional<std::string> def) const {
    const toml::node* n = t.get(k);
    if (n == nullptr) {
      if (!def) fail(prefix + k, "a string (required key is missing)");
      return *def;
    }
    if (!n->is_string()) fail(prefix + k, "a string", n);
    return n->as_string()->get();
  }
  std::string choice(const toml::table& t, const std::string& prefix, const std::string& k,
                     const std::vector<std::string>& allowed, std::optional<std::string> def) const {
    const std::string v = text(t, prefix, k, def);
    for (const auto& a : allowed) {
      if (v == a) return v;
    }
    fail(prefix + k, "one of " + join(std::set<std::string>(allowed.begin(), allowed.end())), t.get(k));
  }
  std::int64_t integer(const toml::table& t, const std::string& prefix, const std::string& k,
                       std::optional<std::int64_t> def, std::int64_t min, std::int64_t max) const {
    const toml::node* n = t.get(k);
    const std::string expected = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    if (n == nullptr) {
      if (!def) fail(prefix + k, expected + " (required key is missing)");
      return *def;
    }
    if (!n->is_integer() || n->as_integer()->get() < min || n->as_integer()->get() > max) fail(prefix + k, expected, n);
    return n->as_integer()->get();
  }
  double number(const toml::table& t, const std::string& prefix, const std::string& k) const {
    const toml::node* n = t.get(k);
    if (n == nullptr) fail(prefix + k, "a number (required key is missing)");
    if (!n->is_number()) fail(prefix + k, "a number", n);
    const double v = n->is_integer() ? static_cast<double>(n->as_integer()->get()) : n->as_floating_point()->get();
    if (!std::isfinite(v)) fail(prefix + k, "a finite number", n);
    return v;
  }
  bool flag(const toml::table& t, const std::string& prefix, const std::string& k, bool def) const {
    const toml::node* n = t.get(k);
    if (n == nullptr) return def;
    if (!n->is_boolean()) fail(prefix + k, "true or false", n);
    return n->as_boolean()->get();
  }

  static std::string join(const std::set<std::string>& words) {
    std::string s;
    for (const auto& w : words) s += (s.empty() ? "" : ", ") + w;
    return s;
  }

  const std::string& path() const { return path_; }
  const toml::table& table() const { return table_; }

 private:
  std::string path_;
  toml::table table_;
};

toml::table parse_toml_file(const std::string& path, const std::string& what) {
  const std::string text = physics::read_regular_file(path, physics::kMaxExperimentFileBytes, what);
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path << ":" << e.source().begin.line << ": malformed TOML: " << e.description();
    throw InputError(s.str());
  }
}

// The base experiment: a path beside the sweep file first, then as `phdlab run` resolves it; never a sweep.
std::string resolve_base(const SweepReader& r, const std::string& base, std::string& kind) {
  std::string path;
  const fs::path p(base);
  std::error_code ec;
  const fs::path beside = fs::path(r.path()).parent_path() / p;
  if (!p.is_absolute() && (base.find('/') != std::string::npos || base.ends_with(".toml")) &&
      fs::is_regular_file(beside, ec)) {
    path = beside.string();
  } else {
    try {
      path = resolve_experiment(base);
    } catch (const InputError& e) {
      r.fail_plain("base", e.what());
    }
  }
  const toml::table t = parse_toml_file(path, "experiment file");
  kind = t["kind"].value_or(std::string());
  if (kind == "sweep") {
    r.fail_plain("base", "'" + base + "' is a sweep file; expected an experiment (a sweep of a sweep is not supported)");
  }
  const auto kinds = runner_kinds();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) {
    r.fail_plain("base", path + " has no known kind (expected one of " +
                             SweepReader::join(std::set<std::string>(kinds.begin(), kinds.end())) + ", got '" + kind + "')");
  }
  return path;
}

// "" when the value fits the key's table entry as far as the entry alone can tell; else what was expected.
std::string check_value(const KeySpec& spec, const toml::node& v) {
  auto number_of = [](const toml::node& n) {
    return n.is_integer() ? static_cast<double>(n.as_integer()->get()) : n.as_floating_point()->get();
  };
  switch (spec.type) {
    case KeyType::kNumber:
    case KeyType::kNumberOrChoice:
      if (v.is_number()) return spec.check(number_of(v));
      if (spec.type == KeyType::kNumber) return "a number";
      return v.is_string() ? "" : "a number or a word";
    case KeyType::kNumbers:
    case KeyType::kNumberTriple: {
      if (v.is_number()) return spec.check(number_of(v));
      if (!v.is_array()) return "a number or an array of numbers";
      for (const toml::node& e : *v.as_array()) {
        if (!e.is_number()) return "an array of numbers";
        if (const std::string bad = spec.check(number_of(e)); !bad.empty()) return "elements " + bad;
      }
      return "";
    }
    case KeyType::kChoice:
      if (!v.is_string()) return "one of " + spec.range_text();
      for (const auto& c : spec.choices) {
        if (c == v.as_string()->get()) return "";
      }
      return "one of " + spec.range_text();
    case KeyType::kBool:
      return v.is_boolean() ? "" : "true or false";
    case KeyType::kInteger:
      return v.is_integer() ? spec.check(static_cast<double>(v.as_integer()->get())) : "an integer";
    case KeyType::kString:
    case KeyType::kName:
      return v.is_string() ? "" : "a string";
    case KeyType::kStrings:
      return v.is_string() || v.is_array() ? "" : "a string or an array of strings";
  }
  return "";
}

// The override text of an axis value: a single number or word for an array key becomes a one-element array.
std::string override_text(const KeySpec& spec, const std::string& text, bool scalar) {
  if (scalar && (spec.type == KeyType::kNumbers || spec.type == KeyType::kStrings)) return "[" + text + "]";
  return text;
}

struct AxisRead {
  SweepAxis axis;
  const KeySpec* spec = nullptr;
  std::vector<bool> scalar;  // per value: not an array
};

AxisRead read_axis(const SweepReader& r, const toml::table& t, size_t i, const KeyTable& keys, const std::string& base,
                   SweepMode mode) {
  const std::string prefix = "axis[" + std::to_string(i) + "].";
  r.check_known(t, prefix, {"key", "values", "from", "to", "num", "scale"});
  AxisRead a;
  a.axis.key = r.text(t, prefix, "key", std::nullopt);
  a.spec = keys.find(a.axis.key);
  if (a.spec == nullptr || a.axis.key == "kind" || a.axis.key == "name") {
    r.fail_plain(prefix + "key", "'" + a.axis.key + "' is not a key a sweep may vary in " + keys.kind() +
                                     " experiments (see `phdlab keys " + base + "`)");
  }
  const bool has_values = t.contains("values");
  const bool has_range = t.contains("from") || t.contains("to") || t.contains("num") || t.contains("scale");
  if (has_values == has_range) {
    r.fail_plain(prefix + "values", has_values ? "give either values or from/to/num, not both"
                                               : "missing: expected values = [...] or from, to and num");
  }
  auto check = [&](const std::string& key, const toml::node& v) {
    if (const std::string bad = check_value(*a.spec, v); !bad.empty()) {
      r.fail(key, bad + " for " + a.axis.key, &v);
    }
  };
  if (has_values) {
    const toml::array* vals = t.get("values")->as_array();
    if (vals == nullptr) r.fail(prefix + "values", "an array of values", t.get("values"));
    if (vals->empty()) r.fail(prefix + "values", "at least one value (an empty axis has no points)", t.get("values"));
    for (size_t k = 0; k < vals->size(); ++k) {
      const toml::node& v = *vals->get(k);
      if (v.is_table()) r.fail(prefix + "values[" + std::to_string(k) + "]", "a number, string, boolean or array", &v);
      check(prefix + "values[" + std::to_string(k) + "]", v);
      a.axis.values.push_back(node_text(v));
      a.scalar.push_back(!v.is_array());
    }
    return a;
  }
  a.axis.is_range = true;
  a.axis.from = r.number(t, prefix, "from");
  a.axis.to = r.number(t, prefix, "to");
  a.axis.log = r.choice(t, prefix, "scale", {"linear", "log"}, std::string("linear")) == "log";
  if (a.spec->type != KeyType::kNumber && a.spec->type != KeyType::kNumbers && a.spec->type != KeyType::kNumberOrChoice) {
    r.fail_plain(prefix + "from", "a range needs a number key; " + a.axis.key + " is a " + a.spec->type_text() +
                                      " (give values = [...])");
  }
  check(prefix + "from", *t.get("from"));
  check(prefix + "to", *t.get("to"));
  if (a.axis.log && (a.axis.from <= 0.0 || a.axis.to <= 0.0)) {
    r.fail(prefix + (a.axis.from <= 0.0 ? "from" : "to"), "a number > 0 with scale = \"log\"",
           t.get(a.axis.from <= 0.0 ? "from" : "to"));
  }
  if (mode == SweepMode::kRandom && !t.contains("num")) return a;
  const std::int64_t num = r.integer(t, prefix, "num", std::nullopt, 1, 1000000);
  for (std::int64_t k = 0; k < num; ++k) {
    const double s = num == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(num - 1);
    double v = a.axis.log ? std::exp(std::log(a.axis.from) + s * (std::log(a.axis.to) - std::log(a.axis.from)))
                          : a.axis.from + s * (a.axis.to - a.axis.from);
    if (k == 0) v = a.axis.from;
    if (k == num - 1 && num > 1) v = a.axis.to;
    a.axis.values.push_back(number_text(v));
    a.scalar.push_back(true);
  }
  return a;
}

// Flattens [set] into "key=value" overrides, each key checked against the base's table.
void read_fixed(const SweepReader& r, const toml::table& t, const std::string& prefix, const KeyTable& keys,
                const std::string& base, std::vector<std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table()) {
      read_fixed(r, *sub, key, keys, base, out);
      continue;
    }
    const KeySpec* spec = keys.find(key);
    if (spec == nullptr || key == "kind") {
      r.fail_plain("set." + key, "not a key of " + keys.kind() + " experiments (see `phdlab keys " + base + "`)");
    }
    if (const std::string bad = check_value(*spec, v); !bad.empty()) r.fail("set." + key, bad, &v);
    out.push_back(key + "=" + node_text(v));
  }
}

// The axis values of every point, by mode (before repeats): [points][axes] value index, or drawn text.
std::vector<std::vector<std::string>> plan_values(const SweepReader& r, const SweepSpec& s,
                                                  const std::vector<AxisRead>& axes) {
  std::vector<std::vector<std::string>> out;
  if (s.mode == SweepMode::kGrid) {
    size_t total = 1;
    for (const auto& a : axes) {
      total *= a.axis.values.size();
      if (total > 10000000) r.fail_plain("axis", "the grid has more than 10^7 points");
    }
    for (size_t p = 0; p < total; ++p) {
      std::vector<std::string> v(axes.size());
      size_t rest = p;
      for (size_t k = axes.size(); k-- > 0;) {  // the last axis varies fastest
        v[k] = axes[k].axis.values[rest % axes[k].axis.values.size()];
        rest /= axes[k].axis.values.size();
      }
      out.push_back(v);
    }
  } else if (s.mode == SweepMode::kZip) {
    const size_t len = axes[0].axis.values.size();
    for (size_t k = 1; k < axes.size(); ++k) {
      if (axes[k].axis.values.size() != len) {
        r.fail_plain("axis[" + std::to_string(k) + "]", "mode = \"zip\" needs axes of equal length (axis[0] has " +
                                                            std::to_string(len) + " values, this one " +
                                                            std::to_string(axes[k].axis.values.size()) + ")");
      }
    }
    for (size_t p = 0; p < len; ++p) {
      std::vector<std::string> v;
      for (const auto& a : axes) v.push_back(a.axis.values[p]);
      out.push_back(v);
    }
  } else {
    std::uint64_t state = static_cast<std::uint64_t>(s.seed);
    for (std::int64_t p = 0; p < s.n; ++p) {
      std::vector<std::string> v;
      for (const auto& a : axes) {
        const double u = static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53;  // [0, 1)
        if (a.axis.is_range) {
          const double x = a.axis.log ? std::exp(std::log(a.axis.from) + u * (std::log(a.axis.to) - std::log(a.axis.from)))
                                      : a.axis.from + u * (a.axis.to - a.axis.from);
          v.push_back(number_text(x));
        } else {
          v.push_back(a.axis.values[std::min(a.axis.values.size() - 1, static_cast<size_t>(u * a.axis.values.size()))]);
        }
      }
      out.push_back(v);
    }
  }
  return out;
}

std::string point_label(const SweepSpec& s, const SweepPoint& p) {
  std::string label;
  for (size_t k = 0; k < s.axes.size(); ++k) label += (k ? ", " : "") + s.axes[k].key + " = " + p.values[k];
  if (p.seed >= 0) label += ", seed = " + std::to_string(p.seed);
  return label;
}

// Reads and checks every point with the base's own reader; the earliest bad point is reported.
void check_points(SweepSpec& s, int jobs, const std::vector<std::size_t>& which) {
  parallel_for(which, jobs, [&](size_t i) {
    SweepPoint& p = s.points[i];
    RunOptions opt;
    opt.overrides = p.overrides;
    opt.overrides_dir = sweep_overrides_dir(s);
    opt.check_only = true;
    opt.progress = false;
    opt.figures = false;
    opt.jobs = 1;
    try {
      p.resolved_toml = run_experiment(s.base, opt).resolved_toml;
    } catch (const InputError& e) {
      throw InputError(s.path + ": point " + std::to_string(p.index) + " (" + point_label(s, p) + "): " + e.what());
    }
    const size_t body = p.resolved_toml.find("\n\n");
    p.run_id = hex_hash(body == std::string::npos ? p.resolved_toml : p.resolved_toml.substr(body + 2));
  });
}

}  // namespace

std::string SweepPoint::folder() const { return std::to_string(index) + "-" + run_id; }

std::int64_t derived_seed(std::int64_t sweep_seed, std::size_t index) {
  std::uint64_t state = static_cast<std::uint64_t>(sweep_seed) * 0x100000001B3ull ^ static_cast<std::uint64_t>(index);
  return static_cast<std::int64_t>(splitmix64(state) >> 33);
}

std::string resolve_sweep(const std::string& name_or_path) {
  std::error_code ec;
  if (fs::exists(name_or_path, ec) && !fs::is_directory(name_or_path, ec)) return name_or_path;
  const bool looks_like_path = name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".toml");
  if (looks_like_path) throw InputError(name_or_path + ": cannot open sweep file");
  const fs::path shipped = fs::path(data_dir()) / "experiments" / (name_or_path + ".toml");
  if (fs::is_regular_file(shipped, ec)) return shipped.string();
  std::string names;
  for (const auto& e : list_experiments()) {
    if (e.name.ends_with("_sweep")) names += (names.empty() ? "" : ", ") + e.name;
  }
  throw InputError("unknown sweep '" + name_or_path + "': not a file and not a shipped sweep (shipped: " + names + ")");
}

namespace {

// The sweep's own top-level keys, the base experiment and [set].
void read_header(const SweepReader& r, SweepSpec& s, std::string& base) {
  const toml::table& t = r.table();
  const std::string kind = r.text(t, "", "kind", std::nullopt);
  if (kind != "sweep") {
    r.fail("kind", std::string("\"sweep\"") + (kind == "rod" || kind == "draco" ? " (this is an experiment: use phdlab run)" : ""),
           t.get("kind"));
  }
  r.check_known(t, "", {"name", "description", "kind", "base", "mode", "seed", "n", "repeats", "timeseries", "set",
                        "axis", "figure"});
  s.name = r.text(t, "", "name", fs::path(s.path).stem().string());
  s.description = r.text(t, "", "description", std::string());
  base = r.text(t, "", "base", std::nullopt);
  s.base = resolve_base(r, base, s.base_kind);
  const KeyTable& keys = key_table(s.base_kind);
  const std::string mode = r.choice(t, "", "mode", {"grid", "zip", "random"}, std::string("grid"));
  s.mode = mode == "grid" ? SweepMode::kGrid : mode == "zip" ? SweepMode::kZip : SweepMode::kRandom;
  s.seed = r.integer(t, "", "seed", 1, 0, std::numeric_limits<std::int64_t>::max());
  if (s.mode == SweepMode::kRandom) {
    s.n = r.integer(t, "", "n", std::nullopt, 1, 10000000);
  } else if (t.contains("n")) {
    r.fail_plain("n", "only used with mode = \"random\"");
  }
  s.repeats = static_cast<int>(r.integer(t, "", "repeats", 1, 1, 100000));
  s.timeseries = r.flag(t, "", "timeseries", false);
  if (!s.timeseries && keys.find("output.timeseries") != nullptr) s.fixed.push_back("output.timeseries=false");
  if (const toml::node* set = t.get("set")) {
    if (!set->is_table()) r.fail("set", "a table of keys of the base experiment", set);
    read_fixed(r, *set->as_table(), "", keys, base, s.fixed);
  }
}

std::vector<AxisRead> read_axes(const SweepReader& r, SweepSpec& s, const std::string& base) {
  const toml::table& t = r.table();
  const toml::array* axes = t.get("axis") ? t.get("axis")->as_array() : nullptr;
  if (axes == nullptr || axes->empty()) r.fail_plain("axis", "missing: expected at least one [[axis]] with a key");
  std::vector<AxisRead> read;
  for (size_t i = 0; i < axes->size(); ++i) {
    const toml::table* at = axes->get(i)->as_table();
    if (at == nullptr) r.fail("axis[" + std::to_string(i) + "]", "a table ([[axis]])", axes->get(i));
    read.push_back(read_axis(r, *at, i, key_table(s.base_kind), base, s.mode));
    for (size_t j = 0; j < i; ++j) {
      if (read[j].axis.key == read[i].axis.key) {
        r.fail_plain("axis[" + std::to_string(i) + "].key", "'" + read[i].axis.key + "' is already axis[" + std::to_string(j) + "]");
      }
    }
    s.axes.push_back(read.back().axis);
  }
  return read;
}

void read_figures(const SweepReader& r, SweepSpec& s) {
  const toml::node* figs = r.table().get("figure");
  if (figs == nullptr) return;
  const toml::array* fa = figs->as_array();
  if (fa == nullptr) r.fail("figure", "an array of tables ([[figure]])", figs);
  for (size_t i = 0; i < fa->size(); ++i) {
    const std::string prefix = "figure[" + std::to_string(i) + "].";
    const toml::table* ft = fa->get(i)->as_table();
    if (ft == nullptr) r.fail("figure[" + std::to_string(i) + "]", "a table ([[figure]])", fa->get(i));
    r.check_known(*ft, prefix, {"metric", "axis", "theory", "title", "x_label", "y_label"});
    SweepFigure f;
    f.metric = r.text(*ft, prefix, "metric", std::nullopt);
    f.axis = r.text(*ft, prefix, "axis", s.axes[0].key);  // an axis key, or a scalar of the cases' summaries
    f.theory = r.flag(*ft, prefix, "theory", true);
    f.title = r.text(*ft, prefix, "title", std::string());
    f.x_label = r.text(*ft, prefix, "x_label", std::string());
    f.y_label = r.text(*ft, prefix, "y_label", std::string());
    s.figures.push_back(f);
  }
}

// Each combination of axis values `repeats` times, in index order, with its overrides.
void plan_points(const SweepReader& r, SweepSpec& s, const std::vector<AxisRead>& read) {
  for (const auto& values : plan_values(r, s, read)) {
    for (int rep = 0; rep < s.repeats; ++rep) {
      SweepPoint p;
      p.index = s.points.size();
      p.values = values;
      p.repeat = rep;
      p.overrides = s.fixed;
      for (size_t k = 0; k < read.size(); ++k) {
        const auto& vals = read[k].axis.values;
        const size_t at = std::find(vals.begin(), vals.end(), values[k]) - vals.begin();
        const bool scalar = at < read[k].scalar.size() ? read[k].scalar[at] : true;  // drawn values are numbers
        p.overrides.push_back(read[k].axis.key + "=" + override_text(*read[k].spec, values[k], scalar));
      }
      if (s.repeats > 1) {
        p.seed = derived_seed(s.seed, p.index);
        p.overrides.push_back("seed=" + std::to_string(p.seed));
      }
      s.points.push_back(std::move(p));
    }
  }
}

}  // namespace

std::string sweep_overrides_dir(const SweepSpec& spec) { return fs::absolute(spec.path).parent_path().string(); }

std::string sweep_base(const std::string& sweep_path) {
  const SweepReader r(sweep_path, parse_toml_file(sweep_path, "sweep file"));
  std::string kind;
  return resolve_base(r, r.text(r.table(), "", "base", std::nullopt), kind);
}

SweepSpec load_sweep(const std::string& name_or_path, int jobs, const SweepPointSelection& select) {
  SweepSpec s;
  s.path = resolve_sweep(name_or_path);
  const SweepReader r(s.path, parse_toml_file(s.path, "sweep file"));
  std::string base;
  read_header(r, s, base);
  const std::vector<AxisRead> axes = read_axes(r, s, base);
  read_figures(r, s);
  plan_points(r, s, axes);
  std::vector<std::size_t> which;
  if (select) {
    which = select(s.points.size());
  } else {
    for (std::size_t i = 0; i < s.points.size(); ++i) which.push_back(i);
  }
  check_points(s, jobs, which);
  return s;
}

bool fully_checked(const SweepSpec& spec) {
  return std::all_of(spec.points.begin(), spec.points.end(), [](const SweepPoint& p) { return !p.run_id.empty(); });
}

std::string manifest_csv(const SweepSpec& spec) {
  if (!fully_checked(spec)) throw std::logic_error("manifest_csv of a sweep whose points were not all checked");
  std::string out = "index,run_id";
  for (const auto& a : spec.axes) {
    out += ',';
    out += csv_field(a.key);
  }
  if (spec.repeats > 1) out += ",repeat,seed";
  out += "\n";
  for (const auto& p : spec.points) {
    out += std::to_string(p.index);
    out += ',';
    out += p.run_id;
    for (const auto& v : p.values) {
      out += ',';
      out += csv_field(v);
    }
    if (spec.repeats > 1) {
      out += ',';
      out += std::to_string(p.repeat);
      out += ',';
      out += std::to_string(p.seed);
    }
    out += "\n";
  }
  return out;
}

}  // namespace phd::exp
