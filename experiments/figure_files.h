// SPDX-License-Identifier: BSD-3-Clause
// Writes a run's figures (PNG + SVG each) on the run's threads: each figure is laid out, rasterised and
// written on its own (render/figure_raster.h) with a Font of its own (FreeType faces are not shared
// between threads), so the files are the same bytes whatever `jobs`.
#pragma once

#include <string>
#include <vector>

#include "render/figure.h"

namespace phd::exp {

struct FigureFile {
  render::Figure figure;
  std::string stem;  // writes "<stem>.png" and "<stem>.svg"
};

// On up to `jobs` threads (0: one per core). Throws the error of the first failed figure in list order
// (phd::InputError when a file cannot be written) after the others have finished.
void write_figure_files(const std::vector<FigureFile>& files, const std::string& font_path, int jobs);

}  // namespace phd::exp
