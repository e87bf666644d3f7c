// SPDX-License-Identifier: BSD-3-Clause
// Config's reads through a key table: the table's entry gives default, range and choices.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "experiments/config.h"

namespace phd::exp {
namespace {

const KeySpec& entry(const KeyTable& table, const std::string& key, std::initializer_list<KeyType> types) {
  const KeySpec& k = table.at(key);
  for (KeyType t : types) {
    if (k.type == t) return k;
  }
  throw std::logic_error("key table '" + table.kind() + "': " + key + " is read as another type than its entry's");
}

// The entry with the read's extra bounds applied (they only narrow it) and its computed default.
KeySpec narrowed(const KeySpec& k, const KeyBounds& b) {
  KeySpec n = k;
  if (b.min && *b.min > n.min) {
    n.min = *b.min;
    n.min_open = false;
  }
  if (b.max && *b.max < n.max) {
    n.max = *b.max;
    n.max_open = false;
  }
  if (b.def) n.def = *b.def;
  return n;
}

template <class T>
std::optional<T> default_of(const KeySpec& k) {
  if (const T* v = std::get_if<T>(&k.def)) return *v;
  if constexpr (std::is_same_v<T, double>) {
    if (const auto* i = std::get_if<std::int64_t>(&k.def)) return static_cast<double>(*i);
  }
  return std::nullopt;
}

}  // namespace

double Config::number(const KeyTable& table, const std::string& key, const KeyBounds& bounds) {
  const KeySpec k = narrowed(entry(table, key, {KeyType::kNumber}), bounds);
  const double v = get_double(key, default_of<double>(k));
  if (const std::string why = k.check(v); !why.empty()) fail(key, why);
  return v;
}

std::int64_t Config::integer(const KeyTable& table, const std::string& key, const KeyBounds& bounds) {
  const KeySpec k = narrowed(entry(table, key, {KeyType::kInteger}), bounds);
  const double lo = k.min_open ? k.min + 1 : k.min, hi = k.max_open ? k.max - 1 : k.max;
  const auto clamp64 = [](double v) {
    if (v <= -9.2e18) return std::numeric_limits<std::int64_t>::min();
    if (v >= 9.2e18) return std::numeric_limits<std::int64_t>::max();
    return static_cast<std::int64_t>(v);
  };
  return get_int_in(key, default_of<std::int64_t>(k), clamp64(std::ceil(lo)), clamp64(std::floor(hi)));
}

bool Config::flag(const KeyTable& table, const std::string& key) {
  return get_bool(key, default_of<bool>(entry(table, key, {KeyType::kBool})));
}

std::string Config::text(const KeyTable& table, const std::string& key, const KeyBounds& bounds) {
  const KeySpec k = narrowed(entry(table, key, {KeyType::kString, KeyType::kName, KeyType::kChoice}), bounds);
  const auto def = default_of<std::string>(k);
  if (k.type == KeyType::kChoice) return get_choice(key, k.choices, def);
  if (k.type == KeyType::kName) return get_name(key, def);
  return get_string(key, def);
}

std::vector<double> Config::numbers(const KeyTable& table, const std::string& key, const KeyBounds& bounds) {
  const KeySpec k = narrowed(entry(table, key, {KeyType::kNumbers, KeyType::kNumberTriple}), bounds);
  const bool triple = k.type == KeyType::kNumberTriple;
  std::vector<double> v = get_doubles(key, default_of<std::vector<double>>(k));
  const size_t lo = triple ? 3 : k.min_items, hi = triple ? 3 : k.max_items;
  if (v.size() < lo || v.size() > hi) {
    std::string want = triple ? "an array of three numbers [x, y, z]"
                       : lo == hi ? "an array of " + std::to_string(lo) + " numbers"
                       : hi == std::numeric_limits<size_t>::max() ? "an array of at least " + std::to_string(lo) + " numbers"
                                                                  : "an array of " + std::to_string(lo) + " to " + std::to_string(hi) + " numbers";
    fail(key, want);
  }
  for (size_t i = 0; i < v.size(); ++i) {
    if (const std::string why = k.check(v[i]); !why.empty()) fail_element(key, i, why);
    if (k.distinct) {
      for (size_t j = 0; j < i; ++j) {
        if (v[j] == v[i]) {  // the words of get_doubles_in's message, which users and tests know
          fail_element(key, i, "distinct values (" + format_number(v[i]) + " is also at [" + std::to_string(j) +
                                   "]: it repeats element " + std::to_string(j) + ")");
        }
      }
    }
  }
  return v;
}

std::vector<std::string> Config::texts(const KeyTable& table, const std::string& key, const KeyBounds& bounds) {
  const KeySpec k = narrowed(entry(table, key, {KeyType::kStrings}), bounds);  // bounds.def: a computed default
  std::vector<std::string> v = get_strings(key, default_of<std::vector<std::string>>(k));
  if (v.size() < k.min_items || v.size() > k.max_items) {
    fail(key, "an array of " + std::to_string(k.min_items) + (k.max_items == k.min_items ? "" : " or more") + " strings");
  }
  for (size_t i = 0; i < v.size(); ++i) {
    if (!k.choices.empty() && std::find(k.choices.begin(), k.choices.end(), v[i]) == k.choices.end()) {
      std::string words;
      for (const auto& w : k.choices) words += (words.empty() ? "\"" : ", \"") + w + "\"";
      fail_element(key, i, "one of " + words);
    }
    if (k.distinct) {
      for (size_t j = 0; j < i; ++j) {
        if (v[j] == v[i]) {
          fail_element(key, i, "distinct names ('" + v[i] + "' twice: it repeats element " + std::to_string(j) + ")");
        }
      }
    }
  }
  return v;
}

std::variant<double, std::string> Config::number_or_word(const KeyTable& table, const std::string& key) {
  const KeySpec& k = entry(table, key, {KeyType::kNumberOrChoice});
  std::optional<std::variant<double, std::string>> def;
  if (const auto d = default_of<double>(k)) def = *d;
  if (const auto w = default_of<std::string>(k)) def = *w;
  const auto v = get_double_or_string(key, def);
  const bool bounded = std::isfinite(k.min) || std::isfinite(k.max);
  const std::string expected = (bounded ? "a number " : "a number or ") + k.range_text();  // [0, 1e4] or "match"
  if (const double* d = std::get_if<double>(&v)) {
    if (!k.check(*d).empty()) fail(key, expected);
  } else if (std::find(k.choices.begin(), k.choices.end(), std::get<std::string>(v)) == k.choices.end()) {
    fail(key, expected);
  }
  return v;
}

}  // namespace phd::exp
