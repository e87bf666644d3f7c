// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/session.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "experiments/config.h"
#include "physics/errors.h"

namespace phd::exp {

double Session::value(int c, const std::string& channel) const {
  const std::vector<std::string>& names = channels();
  const auto it = std::find(names.begin(), names.end(), channel);
  if (it == names.end()) throw std::out_of_range("session: no channel '" + channel + "'");
  return sample(c)[static_cast<std::size_t>(it - names.begin())];
}

void Session::input(const std::string& name, const std::map<std::string, double>&, int) {
  throw InputError("input '" + name + "': this " + kind() + " session takes no live inputs");
}

std::string Session::settings_toml(std::vector<std::string>*) const { return resolved_toml(); }

std::vector<std::string> fold_case_values(const std::vector<std::string>& file, const std::vector<int>& slot,
                                          const std::vector<std::string>& live, std::vector<UnsavedCase>* unsaved) {
  std::vector<std::string> out = file;
  // Stage 1: the value every case of a slot shares, if they share one.
  std::vector<std::optional<std::string>> shared(file.size());
  std::vector<bool> mixed(file.size(), false);
  for (std::size_t c = 0; c < slot.size(); ++c) {
    const auto i = static_cast<std::size_t>(slot[c]);
    if (!shared[i]) shared[i] = live[c];
    else if (*shared[i] != live[c]) mixed[i] = true;
  }
  // Stage 2: a shared value is saved unless another element (as saved) already holds it; slots
  // keeping the file's value claim theirs first, then the moved ones in order.
  std::vector<bool> moved(file.size(), false);
  for (std::size_t i = 0; i < file.size(); ++i) moved[i] = shared[i] && !mixed[i] && *shared[i] != file[i];
  std::vector<std::string> taken;
  for (std::size_t i = 0; i < file.size(); ++i) {
    if (!moved[i]) taken.push_back(file[i]);
  }
  std::vector<bool> twice(file.size(), false);
  for (std::size_t i = 0; i < file.size(); ++i) {
    if (!moved[i]) continue;
    if (std::find(taken.begin(), taken.end(), *shared[i]) != taken.end()) {
      twice[i] = true;
      taken.push_back(file[i]);
      continue;
    }
    out[i] = *shared[i];
    taken.push_back(out[i]);
  }
  // Stage 3: the cases left with a value that is not the one saved.
  if (unsaved) {
    for (std::size_t c = 0; c < slot.size(); ++c) {
      const auto i = static_cast<std::size_t>(slot[c]);
      if (live[c] != out[i]) unsaved->push_back({static_cast<int>(c), twice[i] && !mixed[i]});
    }
  }
  return out;
}

std::string toml_float_list(const std::vector<double>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::string t = Config::format_number(values[i]);
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";  // a float, not an integer: 6.0
    out += (i ? ", " : "") + t;
  }
  return out + "]";
}

double Session::case_parameter(int, const std::string&) const { return std::numeric_limits<double>::quiet_NaN(); }

void Session::hold_link_spring(int, const std::optional<LinkSpring>&) {
  throw InputError("this " + kind() + " session takes no forces on its links");
}

const InputSpec& check_input(std::span<const InputSpec> specs, const std::string& name,
                             std::map<std::string, double>& args) {
  const auto it = std::find_if(specs.begin(), specs.end(), [&](const InputSpec& s) { return s.name == name; });
  if (it == specs.end()) {
    std::string names;
    for (const InputSpec& s : specs) names += (names.empty() ? "" : ", ") + s.name;
    throw InputError("input '" + name + "': unknown (expected one of " + (names.empty() ? "none" : names) + ")");
  }
  for (const auto& entry : args) {
    const std::string& arg = entry.first;  // (not a structured binding: clang 14 cannot capture those)
    const double value = entry.second;
    const auto a = std::find_if(it->args.begin(), it->args.end(), [&](const InputArg& x) { return x.name == arg; });
    if (a == it->args.end()) {
      std::string names;
      for (const InputArg& x : it->args) names += (names.empty() ? "" : ", ") + x.name;
      throw InputError("input '" + name + "': unknown argument '" + arg + "' (expected " + (names.empty() ? "none" : names) + ")");
    }
    const std::vector<std::string>& choices = it->choices;
    if (!choices.empty() && a == it->args.begin() &&
        !(value >= 0.0 && value < static_cast<double>(choices.size()) && value == std::floor(value))) {
      std::string names;
      for (std::size_t i = 0; i < choices.size(); ++i) names += (i ? ", " : "") + std::to_string(i) + " " + choices[i];
      throw InputError("input '" + name + "': argument '" + arg + "': expected the index of one of " + names);
    }
    if (!(std::isfinite(value) && value >= a->min && value <= a->max)) {
      std::ostringstream o;
      o << "input '" << name << "': argument '" << arg << "' = " << value << ": expected a number in [" << a->min << ", "
        << a->max << "]";
      throw InputError(o.str());
    }
  }
  for (const InputArg& a : it->args) args.emplace(a.name, a.def);
  return *it;
}

}  // namespace phd::exp
