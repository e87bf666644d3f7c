#include "experiments/session.h"

#include <algorithm>
#include <stdexcept>

namespace phd::exp {

double Session::value(int c, const std::string& channel) const {
  const std::vector<std::string>& names = channels();
  const auto it = std::find(names.begin(), names.end(), channel);
  if (it == names.end()) throw std::out_of_range("session: no channel '" + channel + "'");
  return sample(c)[static_cast<std::size_t>(it - names.begin())];
}

}  // namespace phd::exp
