// SPDX-License-Identifier: BSD-3-Clause
// Seeded random matrices for the controller tests.
#pragma once

#include <Eigen/Dense>
#include <random>

namespace phd::ctrl::test {

// [r x c] with independent standard normal entries, filled column by column (a fixed order, so a seed
// gives the same matrix everywhere).
inline Eigen::MatrixXd gauss(std::mt19937_64& rng, int r, int c) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd m(r, c);
  for (int j = 0; j < c; ++j)
    for (int i = 0; i < r; ++i) m(i, j) = g(rng);
  return m;
}

}  // namespace phd::ctrl::test
