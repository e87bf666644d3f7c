// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/config.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "experiments/nearest_names.h"
#include "physics/errors.h"
#include "physics/input_file.h"

namespace phd::exp {
namespace {

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : key) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

std::string format_double(double v) { return Config::format_number(v); }

// A TOML basic string: quotes, backslashes and control characters escaped (UTF-8 passes through).
std::string quote(std::string_view text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto u = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\f': out += "\\f"; break;
      case '\r': out += "\\r"; break;
      default:
        if (u < 0x20 || u == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", u);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string toml_key(std::string_view k) {
  const bool bare = !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  return bare ? std::string(k) : quote(k);
}

std::string toml_float(double v) {  // shortest round-trip, and still a float when read back: 2.0, 1e+300
  std::string t = Config::format_number(v);
  if (t.find_first_of(".eEni") == std::string::npos) t += ".0";
  return t;
}

std::string toml_value(const toml::node& n) {
  if (const auto* s = n.as_string()) return quote(s->get());
  if (const auto* f = n.as_floating_point()) return toml_float(f->get());
  if (const auto* i = n.as_integer()) return std::to_string(i->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (size_t k = 0; k < a->size(); ++k) out += (k ? ", " : "") + toml_value(*a->get(k));
    return out + "]";
  }
  if (const auto* t = n.as_table()) {
    std::string out = "{";
    bool first = true;
    for (const auto& [k, v] : *t) {
      out += (first ? " " : ", ") + toml_key(k.str()) + " = " + toml_value(v);
      first = false;
    }
    return out + (first ? "}" : " }");
  }
  std::ostringstream s;  // dates and times: toml++ writes them in TOML syntax
  n.visit([&](auto&& v) { s << v; });
  return s.str();
}

// A TOML number as a double. Integers beyond 2^53 are rounded to the nearest double (toml++'s
// value<double>() gives an empty optional for them, which was then read as a value).
double number_of(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return n.as_floating_point()->get();
}

// Plain keys first, then each sub-table under its [header] (omitted for a table holding only tables).
void write_table(std::string& out, const toml::table& t, const std::string& path) {
  for (const auto& [k, v] : t) {
    if (!v.is_table()) out += toml_key(k.str()) + " = " + toml_value(v) + "\n";
  }
  for (const auto& [k, v] : t) {
    const toml::table* sub = v.as_table();
    if (sub == nullptr) continue;
    const std::string sub_path = (path.empty() ? "" : path + ".") + toml_key(k.str());
    const bool has_plain = sub->empty() || std::any_of(sub->begin(), sub->end(), [](const auto& kv) {
      return !kv.second.is_table();
    });
    if (has_plain) out += (out.empty() ? "[" : "\n[") + sub_path + "]\n";
    write_table(out, *sub, sub_path);
  }
}

std::string describe(const toml::node& n) {
  if (n.is_table()) return "a table";
  if (n.is_array()) return "an array";
  return toml_value(n);
}

// Inserts value at a dotted path, creating tables on the way. Returns false if a non-table is in the way.
bool insert_path(toml::table& root, const std::vector<std::string>& parts, toml::node&& value) {
  toml::table* t = &root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* child = t->get(parts[i]);
    if (child == nullptr) {
      t->insert_or_assign(parts[i], toml::table{});
      child = t->get(parts[i]);
    }
    t = child->as_table();
    if (t == nullptr) return false;
  }
  std::move(value).visit([&](auto&& v) { t->insert_or_assign(parts.back(), std::move(v)); });
  return true;
}

void collect_leaves(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) {
      collect_leaves(*sub, key, out);
    } else {
      out.push_back(key);
    }
  }
}

// One line whatever the text holds: control characters shown escaped.
std::string printable(const std::string& text) {
  const std::string q = quote(text);
  return q.substr(1, q.size() - 2);
}

bool is_key_part(const std::string& part) {
  return !part.empty() && std::all_of(part.begin(), part.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

// A word given unquoted, taken as a string: match, from_current, ../my_rod.urdf. Text holding spaces,
// quotes, brackets, braces, commas, '=' or '#' is meant as TOML syntax and must parse as such.
bool is_bare_word(const std::string& text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::string_view("._/~+-:@%^!*?&$").find(c) != std::string_view::npos;
  });
}

// Applies each override; `origins` gets, per key, where its value came from, for the messages.
void apply_overrides(toml::table& table, const std::vector<std::string>& overrides,
                     std::map<std::string, std::string>& origins) {
  for (const std::string& o : overrides) {
    const std::string shown = "--set '" + printable(o) + "'";
    for (const char ch : o) {
      const auto u = static_cast<unsigned char>(ch);
      if (u < 0x20 || u == 0x7f) {
        throw InputError(shown + ": the value holds a newline or another control character (expected one TOML value "
                                 "on one line)");
      }
    }
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError(shown + ": expected key=value, e.g. --set controller.phd.beta=0.3");
    }
    // Spaces around the key and the value are dropped ("controller.phd.beta = 0.2" as TOML writes it).
    auto trim = [](std::string s) {
      const auto first = s.find_first_not_of(' '), last = s.find_last_not_of(' ');
      return first == std::string::npos ? std::string() : s.substr(first, last - first + 1);
    };
    const std::string key = trim(o.substr(0, eq)), text = trim(o.substr(eq + 1));
    if (key.empty()) throw InputError(shown + ": expected key=value, e.g. --set controller.phd.beta=0.3");
    for (const std::string& part : split_key(key)) {
      if (!is_key_part(part)) {
        throw InputError(shown + ": key '" + key + "' is not a dotted key of letters, digits, '_' and '-' (e.g. sim.dt_s)");
      }
    }
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + text);
    } catch (const toml::parse_error& e) {
      if (!is_bare_word(text)) {
        throw InputError(shown + ": '" + text + "' is not one TOML value (" + std::string(e.description()) +
                         "); write numbers as 0.5, arrays as [1, 2], strings as '\"text\"'");
      }
      parsed = toml::table{{"v", text}};  // a bare word: a string
    }
    if (parsed.size() != 1 || parsed.get("v") == nullptr) {
      throw InputError(shown + ": expected one TOML value after '='");
    }
    // As the value reads once parsed, so that --set sim.engine=warp and Python's set={"sim.engine": "warp"}
    // (sent as "warp" quoted) are told the same.
    const std::string value_text = toml_value(*parsed.get("v"));
    if (!insert_path(table, split_key(key), std::move(*parsed.get("v")))) {
      throw InputError(shown + ": key '" + key + "' goes through a value that is not a table");
    }
    origins[key] = "set as " + key + " = " + value_text + ", not from the file";  // --set, or a session's change
  }
}

}  // namespace

Config Config::load_file(const std::string& path, const std::vector<std::string>& overrides,
                         const std::string& overrides_dir) {
  const std::string text = physics::read_regular_file(path, physics::kMaxExperimentFileBytes, "experiment file");
  Config c;
  c.source_ = path;
  std::error_code ec;
  c.overrides_dir_ = overrides_dir.empty() ? std::filesystem::current_path(ec).string()
                                           : std::filesystem::absolute(overrides_dir, ec).lexically_normal().string();
  try {
    c.table_ = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path << ":" << e.source().begin.line << ": malformed TOML: " << e.description();
    throw InputError(s.str());
  }
  apply_overrides(c.table_, overrides, c.overrides_);
  return c;
}

Config Config::load_string(const std::string& text, const std::string& source_name,
                           const std::vector<std::string>& overrides) {
  Config c;
  c.source_ = source_name;
  try {
    c.table_ = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << source_name << ":" << e.source().begin.line << ": malformed TOML: " << e.description();
    throw InputError(s.str());
  }
  apply_overrides(c.table_, overrides, c.overrides_);
  return c;
}

std::optional<std::string> Config::override_dir(const std::string& key) const {
  if (origin(key).empty()) return std::nullopt;
  if (overrides_dir_.empty()) return std::filesystem::current_path().string();  // load_string's
  return overrides_dir_;
}

void Config::record_text(const std::string& key, const std::string& value) { record_value(key, value); }

void Config::record_texts(const std::string& key, const std::vector<std::string>& values) {
  toml::array a;
  for (const std::string& v : values) a.push_back(v);
  record(key, a);
}

std::string Config::origin(const std::string& key) const {
  for (const auto& [k, text] : overrides_) {
    const bool same = k == key, inside = key.size() > k.size() && key.compare(0, k.size(), k) == 0 && key[k.size()] == '.';
    if (same || inside) return text;
  }
  return "";
}

const toml::node* Config::find(const std::string& key) const {
  const toml::node* n = &table_;
  for (const std::string& part : split_key(key)) {
    const toml::table* t = n->as_table();
    if (t == nullptr) return nullptr;
    n = t->get(part);
    if (n == nullptr) return nullptr;
  }
  return n;
}

bool Config::has(const std::string& key) const { return find(key) != nullptr; }

void Config::fail(const std::string& key, const std::string& expected) const {
  std::string got;
  if (const toml::node* n = find(key)) got = ", got " + describe(*n);
  const std::string from = origin(key);
  throw InputError(source_ + ": key '" + key + "': expected " + expected + got + (from.empty() ? "" : " (" + from + ")"));
}

void Config::fail_element(const std::string& key, size_t index, const std::string& expected) const {
  std::string got;
  if (const toml::node* n = find(key)) {
    if (const toml::array* a = n->as_array(); a != nullptr && index < a->size()) got = ", got " + describe(*a->get(index));
  }
  const std::string from = origin(key);
  throw InputError(source_ + ": key '" + key + "[" + std::to_string(index) + "]': expected " + expected + got +
                   (from.empty() ? "" : " (" + from + ")"));
}

void Config::check_name(const std::string& key, const std::string& name) const {
  const bool ok = !name.empty() && name.size() <= kMaxNameLength && name[0] != '.' &&
                  std::all_of(name.begin(), name.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
                  });
  if (!ok) {
    throw InputError(source_ + ": key '" + key + "': expected a name of 1 to " + std::to_string(kMaxNameLength) +
                     " letters, digits, '.', '_' or '-', not starting with '.' (it names a folder), got " + quote(name));
  }
}

std::string Config::get_name(const std::string& key, std::optional<std::string> def) {
  const std::string v = get_string(key, def);
  check_name(key, v);
  return v;
}

std::string exact_label(double v) {
  char buf[400];  // fixed-point of up to 1e308
  std::snprintf(buf, sizeof buf, "%.2f", v);
  if (std::strtod(buf, nullptr) == v) return buf;
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed).ptr);
}

std::string Config::format_number(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

void Config::record(const std::string& key, const toml::node& value) {
  read_.insert(key);
  toml::node* copy = nullptr;
  toml::table holder;
  value.visit([&](auto&& v) { holder.insert_or_assign("v", v); });
  copy = holder.get("v");
  insert_path(resolved_, split_key(key), std::move(*copy));
}

template <class T>
void Config::record_value(const std::string& key, const T& value) {
  read_.insert(key);
  toml::table holder;
  holder.insert_or_assign("v", value);
  insert_path(resolved_, split_key(key), std::move(*holder.get("v")));
}

double Config::get_double(const std::string& key, std::optional<double> def) {
  const toml::node* n = find(key);
  if (n == nullptr) {
    if (!def) fail(key, "a number (required key is missing)");
    record_value(key, *def);
    return *def;
  }
  if (!n->is_number()) fail(key, "a number");
  const double v = number_of(*n);
  if (!std::isfinite(v)) fail(key, "a finite number");
  record(key, *n);
  return v;
}

double Config::get_double_in(const std::string& key, std::optional<double> def, double min, double max) {
  const double v = get_double(key, def);
  if (v < min || v > max) {
    std::string range;
    if (std::isinf(min)) {
      range = "a number <= " + format_double(max);
    } else if (std::isinf(max)) {
      range = "a number >= " + format_double(min);
    } else {
      range = "a number in [" + format_double(min) + ", " + format_double(max) + "]";
    }
    fail(key, range);
  }
  return v;
}

template <class T, class IsType>
T Config::get_scalar(const std::string& key, const std::optional<T>& def, IsType is_type, const char* expected) {
  const toml::node* n = find(key);
  if (n == nullptr) {
    if (!def) fail(key, std::string(expected) + " (required key is missing)");
    record_value(key, *def);
    return *def;
  }
  if (!is_type(*n)) fail(key, expected);
  record(key, *n);
  return *n->value<T>();
}

std::int64_t Config::get_int(const std::string& key, std::optional<std::int64_t> def) {
  return get_scalar<std::int64_t>(key, def, [](const toml::node& n) { return n.is_integer(); }, "an integer");
}

std::int64_t Config::get_int_in(const std::string& key, std::optional<std::int64_t> def, std::int64_t min,
                                std::int64_t max) {
  const std::int64_t v = get_int(key, def);
  if (v < min || v > max) fail(key, "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return v;
}

bool Config::get_bool(const std::string& key, std::optional<bool> def) {
  return get_scalar<bool>(key, def, [](const toml::node& n) { return n.is_boolean(); }, "true or false");
}

std::string Config::get_string(const std::string& key, std::optional<std::string> def) {
  return get_scalar<std::string>(key, def, [](const toml::node& n) { return n.is_string(); }, "a string");
}

std::string Config::get_choice(const std::string& key, const std::vector<std::string>& allowed,
                               std::optional<std::string> def) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
  const toml::node* n = find(key);
  if (n != nullptr && !n->is_string()) fail(key, "one of " + list);
  const std::string v = get_string(key, def);
  for (const auto& a : allowed) {
    if (a == v) return v;
  }
  fail(key, "one of " + list);
}

std::vector<double> Config::get_doubles(const std::string& key, std::optional<std::vector<double>> def) {
  const toml::node* n = find(key);
  if (n == nullptr) {
    if (!def) fail(key, "an array of numbers (required key is missing)");
    toml::array arr;
    for (double d : *def) arr.push_back(d);
    record_value(key, arr);
    return *def;
  }
  const toml::array* arr = n->as_array();
  if (arr == nullptr) fail(key, "an array of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    if (!e.is_number() || !std::isfinite(number_of(e))) fail_element(key, i, "a finite number");
    out.push_back(number_of(e));
  }
  record(key, *n);
  return out;
}

std::vector<double> Config::get_doubles_in(const std::string& key, std::optional<std::vector<double>> def,
                                           double min, double max, size_t min_count, bool distinct) {
  const std::vector<double> v = get_doubles(key, def);
  const std::string range = std::isinf(max) ? "a number >= " + format_double(min)
                                            : "a number in [" + format_double(min) + ", " + format_double(max) + "]";
  if (v.size() < min_count) {
    fail(key, min_count == 1 ? "at least one number" : "at least " + std::to_string(min_count) + " numbers");
  }
  for (size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] >= min && v[i] <= max)) fail_element(key, i, range);
    if (distinct) {
      for (size_t j = 0; j < i; ++j) {
        if (v[j] == v[i]) fail_element(key, i, "distinct values (" + format_double(v[i]) + " is also at [" + std::to_string(j) + "])");
      }
    }
  }
  return v;
}

std::vector<std::string> Config::get_strings(const std::string& key, std::optional<std::vector<std::string>> def) {
  const toml::node* n = find(key);
  if (n == nullptr) {
    if (!def) fail(key, "an array of strings (required key is missing)");
    toml::array arr;
    for (const auto& s : *def) arr.push_back(s);
    record_value(key, arr);
    return *def;
  }
  const toml::array* arr = n->as_array();
  if (arr == nullptr) fail(key, "an array of strings");
  std::vector<std::string> out;
  for (size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    if (!e.is_string()) fail_element(key, i, "a string");
    out.push_back(*e.value<std::string>());
  }
  record(key, *n);
  return out;
}

std::variant<double, std::string> Config::get_double_or_string(const std::string& key,
                                                               std::optional<std::variant<double, std::string>> def) {
  const toml::node* n = find(key);
  if (n == nullptr) {
    if (!def) fail(key, "a number or a string (required key is missing)");
    if (std::holds_alternative<double>(*def)) {
      record_value(key, std::get<double>(*def));
    } else {
      record_value(key, std::get<std::string>(*def));
    }
    return *def;
  }
  if (n->is_number()) return get_double(key);
  if (n->is_string()) return get_string(key);
  fail(key, "a number or a string");
}

std::vector<std::string> Config::table_keys(const std::string& key) const {
  std::vector<std::string> out;
  const toml::node* n = find(key);
  if (n == nullptr) return out;
  if (const toml::table* t = n->as_table()) {
    for (const auto& [k, v] : *t) out.emplace_back(k.str());
  } else {
    fail(key, "a table");
  }
  return out;
}

void Config::check_unknown_keys() const {
  std::vector<std::string> leaves;
  collect_leaves(table_, "", leaves);
  for (const std::string& k : leaves) {
    if (read_.count(k) == 0) {
      const std::vector<std::string> known(read_.begin(), read_.end());
      const std::vector<std::string> near = nearest_names(k, known, 1, std::max<int>(2, static_cast<int>(k.size()) / 5));
      const std::string from = origin(k);
      throw InputError(source_ + ": unknown key '" + k + "' (" + (from.empty() ? "" : from + "; ") +
                       "misspelt, or not used by this experiment" +
                       (near.empty() ? "" : "; did you mean '" + near[0] + "'?") + ")");
    }
  }
}

std::string Config::resolved_toml() const {
  std::ostringstream s;
  s << "# Resolved experiment: every key used, with its value (defaults and --set overrides included).\n";
  s << "# Source: " << source_ << "\n\n";
  s << to_toml(resolved_);
  return s.str();
}

std::string Config::to_toml(const toml::table& table) {
  std::string out;
  write_table(out, table, "");
  return out;
}

}  // namespace phd::exp
