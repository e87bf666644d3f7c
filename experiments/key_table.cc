// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/key_table.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "experiments/config.h"

namespace phd::exp {
namespace {

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  for (size_t start = 0;;) {
    const size_t dot = s.find('.', start);
    out.push_back(s.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start));
    if (dot == std::string_view::npos) return out;
    start = dot + 1;
  }
}

std::string num(double v) { return Config::format_number(v); }

std::string quoted_list(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "\"" : ", \"") + w + "\"";
  return s;
}

std::string toml_text(const KeyDefault& d) {
  struct V {
    std::string operator()(std::monostate) const { return ""; }
    std::string operator()(double v) const {
      std::string s = num(v);
      if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // a float reads back as a float
      return s;
    }
    std::string operator()(std::int64_t v) const { return std::to_string(v); }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(const std::string& v) const { return "\"" + v + "\""; }
    std::string operator()(const std::vector<double>& v) const {
      std::string s = "[";
      for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + (*this)(v[i]);
      return s + "]";
    }
    std::string operator()(const std::vector<std::string>& v) const {
      std::string s = "[";
      for (size_t i = 0; i < v.size(); ++i) s += (i ? ", \"" : "\"") + v[i] + "\"";
      return s + "]";
    }
  };
  return std::visit(V{}, d);
}

}  // namespace

bool key_matches(std::string_view pattern, std::string_view key) {
  const auto p = split(pattern), k = split(key);
  if (p.size() != k.size()) return false;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] == "<name>") {
      if (k[i].empty()) return false;
    } else if (p[i] != k[i]) {
      return false;
    }
  }
  return true;
}

std::string KeySpec::check(double v) const {
  const bool ok = std::isfinite(v) && (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
  if (ok) return "";
  const std::string r = range_text();
  return r.empty() ? "a finite number" : "a number " + (r[0] == '[' || r[0] == '(' ? "in " + r : r);
}

std::string KeySpec::range_text() const {
  switch (type) {
    case KeyType::kBool:
    case KeyType::kString:
    case KeyType::kName:
      return range_note;
    case KeyType::kChoice:
      return quoted_list(choices);
    case KeyType::kStrings:
      return choices.empty() ? range_note : "each of " + quoted_list(choices);
    default:
      break;
  }
  std::string r;
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (lo && hi) {
    r.push_back(min_open ? '(' : '[');  // piece by piece: GCC 12 warns falsely (-Wrestrict) otherwise
    r += num(min);
    r += ", ";
    r += num(max);
    r.push_back(max_open ? ')' : ']');
  } else if (lo) {
    r.push_back('>');
    if (!min_open) r.push_back('=');
    r.push_back(' ');
    r += num(min);
  } else if (hi) {
    r.push_back('<');
    if (!max_open) r.push_back('=');
    r.push_back(' ');
    r += num(max);
  }
  if (type == KeyType::kNumberOrChoice) {
    if (!r.empty() && r[0] != '[' && r[0] != '(') r.insert(0, "number ");  // not ">= 0 or \"match\""
    r += (r.empty() ? "" : " or ") + quoted_list(choices);
  }
  if (!range_note.empty()) r += (r.empty() ? "" : "; ") + range_note;
  return r;
}

std::string KeySpec::type_text() const {
  switch (type) {
    case KeyType::kNumber: return "number";
    case KeyType::kInteger: return "integer";
    case KeyType::kBool: return "bool";
    case KeyType::kString: return "string";
    case KeyType::kName: return "name";
    case KeyType::kChoice: return "choice";
    case KeyType::kNumbers: return "numbers";
    case KeyType::kStrings: return "strings";
    case KeyType::kNumberOrChoice: return "number|word";
    case KeyType::kNumberTriple: return "[x, y, z]";
  }
  return "";
}

std::string KeySpec::default_text() const {
  if (!default_note.empty()) return default_note;
  if (std::holds_alternative<std::monostate>(def)) return "required";
  return toml_text(def);
}

KeyTable::KeyTable(std::string kind, std::vector<KeySpec> keys) : kind_(std::move(kind)), keys_(std::move(keys)) {
  for (size_t i = 0; i < keys_.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (keys_[i].key == keys_[j].key) throw std::logic_error("key table '" + kind_ + "': " + keys_[i].key + " twice");
    }
    if (keys_[i].description.empty()) throw std::logic_error("key table: " + keys_[i].key + " has no description");
  }
}

const KeySpec* KeyTable::find(std::string_view key) const {
  for (const KeySpec& k : keys_) {
    if (k.key == key) return &k;
  }
  for (const KeySpec& k : keys_) {
    if (key_matches(k.key, key)) return &k;
  }
  return nullptr;
}

const KeySpec& KeyTable::at(std::string_view key) const {
  const KeySpec* k = find(key);
  if (k == nullptr) throw std::logic_error("key table '" + kind_ + "' has no entry for '" + std::string(key) + "'");
  return *k;
}

namespace {

// text in lines of at most `width` characters, broken at spaces; a longer word (a path) is broken after
// its last '/' or ',' that fits, else cut.
std::vector<std::string> wrap(const std::string& text, std::size_t width) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find(' ', at);
    if (end == std::string::npos) end = text.size();
    std::string word = text.substr(at, end - at);
    at = end + 1;
    while (word.size() > width) {
      if (!line.empty()) lines.push_back(std::exchange(line, std::string()));
      std::size_t cut = word.find_last_of("/,", width - 1);
      cut = cut == std::string::npos || cut == 0 ? width : cut + 1;
      lines.push_back(word.substr(0, cut));
      word.erase(0, cut);
    }
    if (!line.empty() && line.size() + 1 + word.size() > width) lines.push_back(std::exchange(line, std::string()));
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty() || lines.empty()) lines.push_back(line);
  return lines;
}

}  // namespace

// Columns no wider than kMax (the key never cut): a long default, range or description continues on the
// next lines, indented, so that a row reads in a terminal; the key stays the first word of its row.
std::string KeyTable::to_text() const {
  const char* head[] = {"key", "type", "default", "allowed", "unit", "description"};
  constexpr std::size_t kMax[] = {SIZE_MAX, 12, 24, 30, 12, 56};
  std::vector<std::array<std::string, 6>> rows;
  rows.push_back({head[0], head[1], head[2], head[3], head[4], head[5]});
  for (const KeySpec& k : keys_) {
    rows.push_back({k.key, k.type_text(), k.default_text(), k.range_text(), k.unit.empty() ? "-" : k.unit, k.description});
  }
  std::array<size_t, 6> width{};
  for (const auto& r : rows) {
    for (size_t c = 0; c < width.size(); ++c) width[c] = std::max(width[c], std::min(r[c].size(), kMax[c]));
  }
  std::string out;
  for (const auto& r : rows) {
    std::array<std::vector<std::string>, 6> cells;
    std::size_t lines = 1;
    for (size_t c = 0; c < cells.size(); ++c) {
      cells[c] = c == 0 ? std::vector<std::string>{r[c]} : wrap(r[c], width[c]);
      lines = std::max(lines, cells[c].size());
    }
    for (std::size_t l = 0; l < lines; ++l) {
      std::string line;
      for (size_t c = 0; c < cells.size(); ++c) {
        const std::string cell = l < cells[c].size() ? cells[c][l] : "";
        line += cell;
        if (c + 1 < cells.size()) line += std::string(width[c] - std::min(width[c], cell.size()) + 2, ' ');
      }
      line.erase(line.find_last_not_of(' ') + 1);
      out += line + "\n";
    }
  }
  return out;
}

}  // namespace phd::exp
