// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/figure_files.h"

#include <numeric>

#include "experiments/parallel.h"
#include "render/figure_raster.h"
#include "render/font.h"

namespace phd::exp {

void write_figure_files(const std::vector<FigureFile>& files, const std::string& font_path, int jobs) {
  std::vector<size_t> order(files.size());
  std::iota(order.begin(), order.end(), size_t{0});
  parallel_for(order, jobs, [&](size_t i) {
    render::Font font(font_path);
    render::write_figure(font, files[i].figure, files[i].stem);
  });
}

}  // namespace phd::exp
