// SPDX-License-Identifier: BSD-3-Clause
// The names a misspelt one most likely meant, for "did you mean" in error messages.
#pragma once

#include <string>
#include <vector>

namespace phd::exp {

// Levenshtein distance (insertions, deletions, substitutions of one character each).
std::size_t edit_distance(const std::string& a, const std::string& b);

// Up to `n` of `candidates`, nearest to `name` first (ties in the candidates' order); only those within
// `max_distance` edits when it is given (>= 0).
std::vector<std::string> nearest_names(const std::string& name, const std::vector<std::string>& candidates,
                                       std::size_t n, int max_distance = -1);

}  // namespace phd::exp
