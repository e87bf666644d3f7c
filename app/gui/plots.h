// SPDX-License-Identifier: BSD-3-Clause
// Line plots drawn with ImGui's draw lists (ImPlot is not packaged): time series over a window of
// time, and x-y curves (a torque-displacement loop). Non-finite samples are never drawn (a line
// breaks there); a series is decimated to one min/max pair per pixel column.
#pragma once

#include <imgui.h>

#include <string>
#include <vector>

#include "app/gui/live_signals.h"

namespace phd::gui {

struct TimeSeries {
  const Ring* t = nullptr;   // [s]
  const Ring* y = nullptr;
  ImU32 color = IM_COL32(0, 0, 0, 255);
  std::string label;
};

// A plot of the series over t in [t0_s, t1_s], y range fitted to what is visible.
void plot_time_series(const char* id, ImVec2 size, const std::vector<TimeSeries>& series, double t0_s, double t1_s,
                      const char* y_label);

// An x-y curve (e.g. tau over q_des - q), both axes fitted.
void plot_xy(const char* id, ImVec2 size, const std::vector<double>& x, const std::vector<double>& y, ImU32 color,
             const char* title, const char* x_label, const char* y_label);

// A Bode magnitude plot: |H| in dB over log frequency, one measured curve and one model curve (thinner,
// darker) per series.
struct BodeSeries {
  const std::vector<double>* f_hz = nullptr;
  std::vector<double> measured_dB, model_dB;   // [f_hz->size()]
  ImU32 color = IM_COL32(0, 0, 0, 255);
};
void plot_bode(const char* id, ImVec2 size, const std::vector<BodeSeries>& series, const char* title);

}  // namespace phd::gui
