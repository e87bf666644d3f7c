// SPDX-License-Identifier: BSD-3-Clause
// The keys of an experiment kind, declared once: dotted key, type, default, allowed range or choices,
// unit and a one-line description. The experiment reader (Config's table reads), --set, sessions'
// set(), the GUI's widgets and `phdlab keys` all read this one table, so a range is checked in one
// place.
//
//   const KeyTable& t = rod_keys();
//   double dt_s = config.number(t, "sim.dt_s");                   // default and range from the table
//   double k = config.number(t, "controller." + name + ".k");      // matches "controller.<name>.k"
//   double ts = config.number(t, "reference.step_time_s", {.max = duration_s});  // a bound set by another key
//
// A range that depends on other keys is written in the entry's `range_note` ("<= sim.duration_s") for
// people, and passed by the reader as a KeyBounds for the check.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace phd::exp {

enum class KeyType {
  kNumber,         // a finite float (an integer in the file reads as one too)
  kInteger,        // a TOML integer
  kBool,
  kString,
  kName,           // a string that becomes a path component: [A-Za-z0-9._-], not starting with '.'
  kChoice,         // one word of `choices`
  kNumbers,        // an array of numbers, each in [min, max]
  kStrings,        // an array of strings (each one of `choices` when choices are given)
  kNumberOrChoice, // a number in [min, max] or one word of `choices` (pd.b = "match")
  kNumberTriple,   // an array of exactly three numbers, each in [min, max] (a point or vector)
};

// A default: none (the key is required, or its default is computed from other keys: see default_note).
using KeyDefault = std::variant<std::monostate, double, std::int64_t, bool, std::string, std::vector<double>,
                                std::vector<std::string>>;

struct KeySpec {
  std::string key{};                  // dotted; a segment "<name>" stands for any table name
  KeyType type = KeyType::kNumber;
  KeyDefault def{};
  double min = -std::numeric_limits<double>::infinity();  // inclusive bounds of numbers and elements
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;                // (min, ...  and  ..., max)
  std::vector<std::string> choices{};
  std::string unit{};                 // "s", "N m/rad", "kg"; empty for none
  std::string description{};          // one line
  std::string default_note{};         // for a computed default: "sim.duration_s - excitation.start_s"
  std::string range_note{};           // bounds set by other keys, checked by the reader: "<= sim.duration_s"
  std::size_t min_items = 0;        // arrays
  std::size_t max_items = std::numeric_limits<std::size_t>::max();
  bool distinct = false;            // arrays: no value twice

  // "" when v is allowed, else what was expected ("a number in [0, 1)").
  std::string check(double v) const;
  // The allowed values as people read them: "[1e-06, 0.01]", "(-1, 1]", ">= 0", "pd, phd", "".
  std::string range_text() const;
  std::string type_text() const;     // "number", "integer", "bool", "string", "choice", "numbers"...
  std::string default_text() const;  // TOML text of the default, the default note, or "required"
};

// Extra bounds for one read, set by other keys (each narrows the table's range; never widens it).
struct KeyBounds {
  std::optional<double> min{}, max{};
  std::optional<KeyDefault> def{};    // a computed default
};

class KeyTable {
 public:
  KeyTable(std::string kind, std::vector<KeySpec> keys);
  const std::string& kind() const { return kind_; }
  const std::vector<KeySpec>& keys() const { return keys_; }
  // The entry for a concrete key ("controller.phd.k" matches "controller.<name>.k"), or null.
  const KeySpec* find(std::string_view key) const;
  // As find(); a key missing from the table is a bug of the reader: std::logic_error.
  const KeySpec& at(std::string_view key) const;
  // `phdlab keys`: a header and one aligned row per key (key, type, default, range, unit, description).
  std::string to_text() const;

 private:
  std::string kind_;
  std::vector<KeySpec> keys_;
};

// True when `pattern` (with "<name>" segments) matches the dotted `key`.
bool key_matches(std::string_view pattern, std::string_view key);

}  // namespace phd::exp
