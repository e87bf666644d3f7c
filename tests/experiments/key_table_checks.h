// SPDX-License-Identifier: BSD-3-Clause
// Checks that an experiment kind's key table is the one source of its keys, usable for every kind:
//   - every key a shipped file uses has an entry (expect_file_keys_in_table);
//   - for every numeric entry with a constant bound, a value just outside it is refused by the kind's
//     reader, naming the key, with the table's range in the message unless a bound set by other keys
//     (range_note) narrows it (expect_reader_enforces_table_bounds).
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "experiments/config.h"
#include "experiments/key_table.h"
#include "physics/errors.h"

namespace phd::exp::testing {

// The dotted keys of a TOML file's values (arrays are values; tables are walked).
inline std::vector<std::string> file_keys(const std::string& toml_path) {
  std::vector<std::string> out;
  std::function<void(const toml::table&, const std::string&)> walk = [&](const toml::table& t, const std::string& prefix) {
    for (const auto& [k, v] : t) {
      const std::string key = prefix + std::string(k.str());
      if (const toml::table* sub = v.as_table()) {
        walk(*sub, key + ".");
      } else {
        out.push_back(key);
      }
    }
  };
  walk(toml::parse_file(toml_path), "");
  return out;
}

inline void expect_file_keys_in_table(const KeyTable& table, const std::string& toml_path) {
  const std::vector<std::string> keys = file_keys(toml_path);
  EXPECT_FALSE(keys.empty()) << toml_path;
  for (const std::string& k : keys) EXPECT_NE(table.find(k), nullptr) << toml_path << ": key '" << k << "' has no entry";
}

// What to set for one entry: the concrete key ("controller.phd.beta" for "controller.<name>.beta") and
// overrides that make the reader read it (render.camera.mode = "orbit" for orbit_period_s). An empty
// key skips the entry (say why at the call).
struct BoundProbe {
  std::string key;
  std::vector<std::string> extra_overrides;
};

// A TOML value just outside a bound of `k`, for an entry of each numeric type; `below`: under min.
inline std::string value_outside(const KeySpec& k, bool below) {
  const double bound = below ? k.min : k.max;
  const bool open = below ? k.min_open : k.max_open;
  std::string number;
  if (k.type == KeyType::kInteger) {
    number = std::to_string(static_cast<long long>(below ? std::ceil(bound) - 1 : std::floor(bound) + 1));
  } else {
    const double v = open ? bound : std::nextafter(bound, below ? -INFINITY : INFINITY);
    number = Config::format_number(v);
    if (number.find_first_of(".eEn") == std::string::npos) number += ".0";
  }
  if (k.type == KeyType::kNumberTriple) return "[" + number + ", 0.0, 0.0]";
  if (k.type == KeyType::kNumbers) {
    std::vector<double> rest;
    if (const auto* d = std::get_if<std::vector<double>>(&k.def)) rest = *d;
    std::string s = "[" + number;
    for (std::size_t i = 1; i < std::max<std::size_t>(k.min_items, 1) && i < rest.size(); ++i) {
      s += ", " + Config::format_number(rest[i]);
    }
    return s + "]";
  }
  return number;
}

// read(overrides): reads the experiment with the overrides as the kind's runner does (throws InputError).
inline void expect_reader_enforces_table_bounds(const KeyTable& table, const std::function<BoundProbe(const KeySpec&)>& probe,
                                                const std::function<void(const std::vector<std::string>&)>& read) {
  int checked = 0;
  for (const KeySpec& k : table.keys()) {
    const bool numeric = k.type == KeyType::kNumber || k.type == KeyType::kInteger || k.type == KeyType::kNumbers ||
                         k.type == KeyType::kNumberOrChoice || k.type == KeyType::kNumberTriple;
    if (!numeric) continue;
    const BoundProbe p = probe(k);
    if (p.key.empty()) continue;
    for (const bool below : {true, false}) {
      if (!std::isfinite(below ? k.min : k.max)) continue;
      const std::string value = value_outside(k, below);
      std::vector<std::string> overrides = p.extra_overrides;
      overrides.push_back(p.key + "=" + value);
      std::string message;
      try {
        read(overrides);
      } catch (const InputError& e) {
        message = e.what();
      }
      SCOPED_TRACE(p.key + " = " + value);
      ASSERT_FALSE(message.empty()) << "a value outside the table's range was accepted";
      EXPECT_NE(message.find("key '" + p.key), std::string::npos) << message;
      // The message quotes the table's range (one source), unless other keys narrow it for this read.
      if (k.range_note.empty() && k.type != KeyType::kInteger) {
        const std::string r = k.range_text();
        EXPECT_NE(message.find(r.substr(0, r.find(" or "))), std::string::npos) << message;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

}  // namespace phd::exp::testing
