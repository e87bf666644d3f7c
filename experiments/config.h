// Experiment files: TOML read key by key, with command-line overrides (--set a.b.c=value).
//
// Every key that is read is recorded with the value actually used (defaults included), so the fully
// resolved file can be written next to the results; keys present in the file but never read are
// reported as unknown by check_unknown_keys(). All errors are phd::InputError with one line:
//   "<file>: key 'controller.phd.beta': expected a number in [0, 1), got 1.5"
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <toml++/toml.h>
#include <variant>
#include <vector>

namespace phd::exp {

class Config {
 public:
  // Parses a file, then applies overrides "dotted.key=value" (value in TOML syntax; bare words are strings).
  static Config load_file(const std::string& path, const std::vector<std::string>& overrides = {});
  static Config load_string(const std::string& text, const std::string& source_name,
                            const std::vector<std::string>& overrides = {});

  const std::string& source() const { return source_; }
  bool has(const std::string& key) const;

  // Typed reads. With a default the key is optional; without, it is required.
  double get_double(const std::string& key, std::optional<double> def = std::nullopt);
  // Read and check min <= value <= max (inclusive); use +-infinity for an open side.
  double get_double_in(const std::string& key, std::optional<double> def, double min, double max);
  std::int64_t get_int(const std::string& key, std::optional<std::int64_t> def = std::nullopt);
  bool get_bool(const std::string& key, std::optional<bool> def = std::nullopt);
  std::string get_string(const std::string& key, std::optional<std::string> def = std::nullopt);
  // One of the allowed words.
  std::string get_choice(const std::string& key, const std::vector<std::string>& allowed,
                         std::optional<std::string> def = std::nullopt);
  std::vector<double> get_doubles(const std::string& key, std::optional<std::vector<double>> def = std::nullopt);
  std::vector<std::string> get_strings(const std::string& key,
                                       std::optional<std::vector<std::string>> def = std::nullopt);
  // A number or a word (e.g. pd.b = "match").
  std::variant<double, std::string> get_double_or_string(const std::string& key,
                                                          std::optional<std::variant<double, std::string>> def);
  // Names of the sub-tables/keys of a table ("controller" -> {"pd", "phd"}); empty if absent.
  std::vector<std::string> table_keys(const std::string& key) const;

  // Throws InputError naming the first key present in the file and never read.
  void check_unknown_keys() const;
  // Throws InputError "<file>: key '<key>': expected <expected>".
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;

  // The resolved experiment as TOML text: every key read, with the value used.
  std::string resolved_toml() const;

 private:
  Config() = default;
  const toml::node* find(const std::string& key) const;
  void record(const std::string& key, const toml::node& value);
  template <class T>
  void record_value(const std::string& key, const T& value);
  template <class T, class IsType>
  T get_scalar(const std::string& key, const std::optional<T>& def, IsType is_type, const char* expected);

  std::string source_;
  toml::table table_;
  toml::table resolved_;
  std::set<std::string> read_;
};

}  // namespace phd::exp
