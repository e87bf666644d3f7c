// SPDX-License-Identifier: BSD-3-Clause
// The colours of cases, the same in every figure, video, snapshot and the GUI: a hue per controller, by
// its law (PHD blue, PD red, mass-dependent damping green; others purple, brown, grey), from dark (shade 0)
// to light (shade 1) along a second dimension: the tip masses or payloads, or a sweep's other axes.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace phd::render {

enum class LawHue : std::size_t { kPhd = 0, kPd = 1, kMassDependent = 2, kOther = 3 };
inline constexpr std::size_t kHues = 6;

// Distinct hues for an experiment's controllers in file order: each its law's, unless an earlier one
// took it; then (and for kOther) the first hue not yet taken from kOther on (then from 0, then again).
std::vector<std::size_t> controller_hues(const std::vector<LawHue>& laws);

// RGBA in [0, 1] for hue number `hue` (mod kHues) at `shade` in [0, 1].
Eigen::Vector4d case_rgba(std::size_t hue, double shade = 0.0);

// The shade of variant i of n (0 for the first, 1 for the last; 0 when n <= 1).
inline double shade_of(std::size_t i, std::size_t n) { return n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0; }

}  // namespace phd::render
