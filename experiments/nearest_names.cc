// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/nearest_names.h"

#include <algorithm>

namespace phd::exp {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::vector<std::string> nearest_names(const std::string& name, const std::vector<std::string>& candidates,
                                       std::size_t n, int max_distance) {
  std::vector<std::pair<std::size_t, std::size_t>> near;  // (distance, position in candidates)
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const std::size_t d = edit_distance(name, candidates[k]);
    if (max_distance < 0 || d <= static_cast<std::size_t>(max_distance)) near.emplace_back(d, k);
  }
  std::stable_sort(near.begin(), near.end());
  std::vector<std::string> out;
  for (std::size_t k = 0; k < near.size() && k < n; ++k) out.push_back(candidates[near[k].second]);
  return out;
}

}  // namespace phd::exp
