// SPDX-License-Identifier: BSD-3-Clause
// Experiment files: TOML read key by key, with command-line overrides (--set a.b.c=value).
//
// Every key that is read is recorded with the value actually used (defaults included), so the fully
// resolved file can be written next to the results; keys present in the file but never read are
// reported as unknown by check_unknown_keys(). All errors are phd::InputError with one line:
//   "<file>: key 'controller.phd.beta': expected a number in [0, 1), got 1.5"
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <toml++/toml.h>
#include <variant>
#include <vector>

#include "experiments/key_table.h"

namespace phd::exp {

// A number as a part of a file or folder name: two decimals when they give back v exactly (0.66, 4.56,
// 0.00: the names of the shipped cases), else the shortest fixed-point text that reads back as v (1.001,
// 1.004). Distinct values give distinct labels, since each label reads back as its own value.
std::string exact_label(double v);

class Config {
 public:
  // Parses a file, then applies overrides "dotted.key=value" (value in TOML syntax; bare words are strings).
  // overrides_dir: where a relative path given by an override is looked for first (the command line's
  // and Python's: the current directory, the default; a sweep's: the sweep file's folder).
  static Config load_file(const std::string& path, const std::vector<std::string>& overrides = {},
                          const std::string& overrides_dir = "");
  static Config load_string(const std::string& text, const std::string& source_name,
                            const std::vector<std::string>& overrides = {});

  const std::string& source() const { return source_; }
  // The folder a relative path under `key` is looked for in first: overrides_dir when an override set
  // the key (or a table holding it), else none.
  std::optional<std::string> override_dir(const std::string& key) const;
  // Records `value` as the value used for `key` in resolved_toml() (a path made absolute, so that the
  // resolved experiment runs the same from its output folder).
  void record_text(const std::string& key, const std::string& value);
  void record_texts(const std::string& key, const std::vector<std::string>& values);
  bool has(const std::string& key) const;

  // Typed reads. With a default the key is optional; without, it is required.
  double get_double(const std::string& key, std::optional<double> def = std::nullopt);
  // Read and check min <= value <= max (inclusive); use +-infinity for an open side.
  double get_double_in(const std::string& key, std::optional<double> def, double min, double max);
  std::int64_t get_int(const std::string& key, std::optional<std::int64_t> def = std::nullopt);
  // Read and check min <= value <= max, so that narrowing to int afterwards cannot truncate.
  std::int64_t get_int_in(const std::string& key, std::optional<std::int64_t> def, std::int64_t min, std::int64_t max);
  bool get_bool(const std::string& key, std::optional<bool> def = std::nullopt);
  std::string get_string(const std::string& key, std::optional<std::string> def = std::nullopt);
  // One of the allowed words.
  std::string get_choice(const std::string& key, const std::vector<std::string>& allowed,
                         std::optional<std::string> def = std::nullopt);
  std::vector<double> get_doubles(const std::string& key, std::optional<std::vector<double>> def = std::nullopt);
  // Every element in [min, max] (a bad one is named by its index: "key 'robot.tip_masses_kg[1]'"), at
  // least min_count of them; distinct: no value twice.
  std::vector<double> get_doubles_in(const std::string& key, std::optional<std::vector<double>> def, double min,
                                     double max, size_t min_count = 1, bool distinct = false);
  std::vector<std::string> get_strings(const std::string& key,
                                       std::optional<std::vector<std::string>> def = std::nullopt);
  // A number or a word (e.g. pd.b = "match").
  std::variant<double, std::string> get_double_or_string(const std::string& key,
                                                          std::optional<std::variant<double, std::string>> def);
  // A name that becomes a path component (experiment, controller, case): see check_name.
  std::string get_name(const std::string& key, std::optional<std::string> def = std::nullopt);
  // Throws "<file>: key '<key>': expected a name of letters, digits, '.', '_' or '-' ..." unless name is
  // 1..kMaxNameLength characters of [A-Za-z0-9._-] not starting with '.'.
  void check_name(const std::string& key, const std::string& name) const;
  static constexpr size_t kMaxNameLength = 64;
  // Names of the sub-tables/keys of a table ("controller" -> {"pd", "phd"}); empty if absent.
  std::vector<std::string> table_keys(const std::string& key) const;

  // Reads through a key table (experiments/key_table.h): the entry for `key` gives the type, default,
  // range and choices; `bounds` narrows the range (bounds set by other keys) or gives a computed
  // default. A key the table lacks is a bug of the reader (std::logic_error). Defined in config_keys.cc.
  double number(const KeyTable& table, const std::string& key, const KeyBounds& bounds = {});
  std::int64_t integer(const KeyTable& table, const std::string& key, const KeyBounds& bounds = {});
  bool flag(const KeyTable& table, const std::string& key);
  std::string text(const KeyTable& table, const std::string& key, const KeyBounds& bounds = {});  // string, name, choice
  std::vector<double> numbers(const KeyTable& table, const std::string& key, const KeyBounds& bounds = {});  // also triples
  std::vector<std::string> texts(const KeyTable& table, const std::string& key, const KeyBounds& bounds = {});  // bounds: a computed default
  std::variant<double, std::string> number_or_word(const KeyTable& table, const std::string& key);

  // Throws InputError naming the first key present in the file and never read.
  void check_unknown_keys() const;
  // Throws InputError "<file>: key '<key>': expected <expected>".
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
  // Throws InputError "<file>: key '<key>[<index>]': expected <expected>, got <element>".
  [[noreturn]] void fail_element(const std::string& key, size_t index, const std::string& expected) const;

  // The resolved experiment as TOML text: every key read, with the value used. Numbers are written in
  // their shortest round-trip form (0.3, not 0.29999999999999999); floats keep a '.' or an exponent so
  // that they read back as floats (2.0, not 2).
  std::string resolved_toml() const;
  // A TOML table written the same way (for tests: the text reads back to an equal table).
  static std::string to_toml(const toml::table& table);
  // A number as resolved_toml and the messages print it: the shortest text that reads back as v.
  static std::string format_number(double v);

 private:
  Config() = default;
  const toml::node* find(const std::string& key) const;
  void record(const std::string& key, const toml::node& value);
  template <class T>
  void record_value(const std::string& key, const T& value);
  template <class T, class IsType>
  T get_scalar(const std::string& key, const std::optional<T>& def, IsType is_type, const char* expected);

  // "set as key = value, not from the file" when `key` (or a table holding it) came from an override
  // (--set, or a session's change), else "".
  std::string origin(const std::string& key) const;

  std::string source_;
  std::string overrides_dir_;  // absolute
  std::map<std::string, std::string> overrides_;  // key -> "set as key = value, not from the file"
  toml::table table_;
  toml::table resolved_;
  std::set<std::string> read_;
};

}  // namespace phd::exp
