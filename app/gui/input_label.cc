// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/input_label.h"

#include <algorithm>
#include <cctype>

namespace phd::gui {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

std::string input_arg_label(const exp::InputArg& arg) {
  // The unit: the first [...] of the description.
  std::string unit;
  const std::size_t open = arg.description.find('[');
  const std::size_t close = open == std::string::npos ? open : arg.description.find(']', open);
  if (close != std::string::npos) unit = arg.description.substr(open + 1, close - open - 1);
  // The name: the unit suffix removed, spelt with or without its spaces ("_Nms", "_rad_s", "_hz").
  std::string name = arg.name;
  if (!unit.empty()) {
    std::string joined = unit, underscored = unit;
    joined.erase(std::remove(joined.begin(), joined.end(), ' '), joined.end());
    std::replace(underscored.begin(), underscored.end(), ' ', '_');
    const std::string low = lower(name);
    for (const std::string& spelling : {lower(joined), lower(underscored)}) {
      if (ends_with(low, spelling) && low[low.size() - spelling.size() - 1] == '_') {
        name.resize(name.size() - spelling.size() - 1);
        break;
      }
    }
  }
  std::replace(name.begin(), name.end(), '_', ' ');
  return unit.empty() ? name : name + " [" + unit + "]";
}

}  // namespace phd::gui
