#include "experiments/config.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "physics/errors.h"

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

std::string describe(const toml::node& n) {
  std::ostringstream s;
  if (n.is_string()) {
    s << '"' << *n.value<std::string>() << '"';
  } else if (n.is_table()) {
    s << "a table";
  } else if (n.is_array()) {
    s << "an array";
  } else {
    n.visit([&](auto&& v) { s << v; });
  }
  return s.str();
}

// A TOML number as a double. Integers beyond 2^53 are rounded to the nearest double (toml++'s
// value<double>() gives an empty optional for them, which was then read as a value).
double number_of(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return n.as_floating_point()->get();
}

std::string format_double(double v) {  // shortest form that reads back as v: 1e-06, 0.01, 3138.45...
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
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

void apply_overrides(toml::table& table, const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError("--set '" + o + "': expected key=value, e.g. --set controller.phd.beta=0.3");
    }
    const std::string key = o.substr(0, eq), text = o.substr(eq + 1);
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + text);
    } catch (const toml::parse_error&) {
      parsed = toml::table{{"v", text}};  // a bare word: a string
    }
    if (!insert_path(table, split_key(key), std::move(*parsed.get("v")))) {
      throw InputError("--set '" + o + "': key '" + key + "' goes through a value that is not a table");
    }
  }
}

}  // namespace

Config Config::load_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": cannot open experiment file");
  Config c;
  c.source_ = path;
  try {
    c.table_ = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path << ":" << e.source().begin.line << ": malformed TOML: " << e.description();
    throw InputError(s.str());
  }
  apply_overrides(c.table_, overrides);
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
  apply_overrides(c.table_, overrides);
  return c;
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
  throw InputError(source_ + ": key '" + key + "': expected " + expected + got);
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
  for (const auto& e : *arr) {
    if (!e.is_number() || !std::isfinite(number_of(e))) fail(key, "an array of finite numbers");
    out.push_back(number_of(e));
  }
  record(key, *n);
  return out;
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
  for (const auto& e : *arr) {
    if (!e.is_string()) fail(key, "an array of strings");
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
      throw InputError(source_ + ": unknown key '" + k + "' (misspelt, or not used by this experiment)");
    }
  }
}

std::string Config::resolved_toml() const {
  std::ostringstream s;
  s << "# Resolved experiment: every key used, with its value (defaults and --set overrides included).\n";
  s << "# Source: " << source_ << "\n\n";
  s << toml::toml_formatter(resolved_);
  s << "\n";
  return s.str();
}

}  // namespace phd::exp
