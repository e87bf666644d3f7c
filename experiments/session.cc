// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/session.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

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
