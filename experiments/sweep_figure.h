// SPDX-License-Identifier: BSD-3-Clause
// Figures of a sweep: a metric of each case's summary over one axis, one line per controller, with the
// theory lines where they exist (a metric holding "zeta": PD b / (2 sqrt(k J)) from each case's law and
// inertia, PHD beta / pi), log axes along a log axis ([[figure]] in the sweep file, sweep_spec.h).
#pragma once

#include <memory>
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
// no point to draw yet (a partial sweep) is skipped.
std::vector<std::string> write_sweep_figures(const SweepSpec& spec, const SweepTable& table, const std::string& dir);

// write_sweep_figures in stages, so that a sweep can get the renderer ready while its points run
// (run_sweep): open() makes the OpenGL context (it sets llvmpipe's thread count in the environment, so
// call it before other threads start), prepare() the renderer and one throw-away drawing of a sweep
// figure's kind (llvmpipe compiles its shaders on the first draw, most of a first figure's time), write()
// the figures, their PNG and SVG files `threads` at a time. Every call on one thread (the context's).
// The throw-away drawing has no text (the glyph atlas stays empty), so the files are those of
// write_sweep_figures, bit for bit.
class SweepFigureWriter {
 public:
  explicit SweepFigureWriter(int threads = 1);
  ~SweepFigureWriter();
  SweepFigureWriter(const SweepFigureWriter&) = delete;
  SweepFigureWriter& operator=(const SweepFigureWriter&) = delete;

  void open();
  void prepare();
  std::vector<std::string> write(const SweepSpec& spec, const SweepTable& table, const std::string& dir);

 private:
  struct Gl;
  int threads_;
  std::unique_ptr<Gl> gl_;
  bool prepared_ = false;
};

}  // namespace phd::exp
