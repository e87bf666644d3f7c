// SPDX-License-Identifier: BSD-3-Clause
// Figures of a sweep: a metric of each case's summary over one axis, one line per controller, with the
// theory lines where they exist (a metric holding "zeta": PD b / (2 sqrt(k J)) from each case's law and
// inertia, PHD beta / pi), log axes along a log axis ([[figure]] in the sweep file, sweep_spec.h).
#pragma once

#include <string>
#include <vector>

#include "experiments/sweep_collect.h"
#include "experiments/sweep_spec.h"
#include "render/figure.h"

namespace phd::exp {

// The figure's description (no rendering): for tests and the GUI.
render::Figure sweep_figure(const SweepSpec& spec, const SweepFigure& figure, const SweepTable& table);

// The file stem of a figure: "zeta_frf_over_tip_masses_kg".
std::string sweep_figure_stem(const SweepFigure& figure);

// Writes DIR/figures/<stem>.png and .svg of each [[figure]]; returns the stems written. A figure with
// no point to draw yet (a partial sweep) is skipped. The figures are written on up to `jobs` threads (0: one
// per core), the same bytes whatever `jobs`.
std::vector<std::string> write_sweep_figures(const SweepSpec& spec, const SweepTable& table, const std::string& dir,
                                             int jobs = 0);

}  // namespace phd::exp
