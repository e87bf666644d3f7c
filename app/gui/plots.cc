// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/plots.h"

#include "app/gui/plot_ticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace phd::gui {
namespace {

constexpr float kMarginLeft_px = 52.0f, kMarginBottom_px = 18.0f, kMarginTop_px = 18.0f, kMarginRight_px = 8.0f;

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  void finish() {  // an empty or flat range still spans something
    if (!(lo <= hi)) lo = -1.0, hi = 1.0;
    const double pad = std::max((hi - lo) * 0.06, std::max(std::abs(hi), std::abs(lo)) * 1e-6 + 1e-12);
    lo -= pad, hi += pad;
  }
};

// A curve, anti-aliased (the window turns anti-aliasing off for its other lines, all horizontal or
// vertical).
void draw_curve(ImDrawList* dl, const std::vector<ImVec2>& points, ImU32 color, float thickness) {
  if (points.size() < 2) return;
  const ImDrawListFlags flags = dl->Flags;
  dl->Flags |= ImDrawListFlags_AntiAliasedLines;
  dl->AddPolyline(points.data(), static_cast<int>(points.size()), color, ImDrawFlags_None, thickness);
  dl->Flags = flags;
}

// The frame, grid and tick labels; returns the plotting rectangle.
void draw_axes(ImDrawList* dl, ImVec2 p0, ImVec2 p1, const Range& xr, const Range& yr, const char* title,
               const char* x_label) {
  dl->AddRectFilled(p0, p1, IM_COL32(255, 255, 255, 255));
  const ImU32 grid = IM_COL32(225, 228, 235, 255), text = IM_COL32(60, 60, 70, 255);
  // Round-valued ticks (plot_ticks.h): about 4 y intervals, and as many x intervals as fit their labels
  // (1 to 4).
  const int nx = std::clamp(static_cast<int>((p1.x - p0.x) / 70.0f), 1, 4);
  for (const AxisTick& t : axis_ticks(yr.lo, yr.hi, 4, 3)) {
    const float y = p1.y - (p1.y - p0.y) * static_cast<float>((t.value - yr.lo) / (yr.hi - yr.lo));
    dl->AddLine(ImVec2(p0.x, y), ImVec2(p1.x, y), grid);
    const float tw = ImGui::CalcTextSize(t.label.c_str()).x;  // right-aligned, a long label reaching into the margin
    dl->AddText(ImVec2(std::max(p0.x - kMarginLeft_px - 6.0f, p0.x - 3.0f - tw), y - 7.0f), text, t.label.c_str());
  }
  // Labels from the right, each left out where it would touch the one after it (a narrow plot keeps
  // its right-hand labels).
  const std::vector<AxisTick> xt = axis_ticks(xr.lo, xr.hi, nx);
  float next_left = std::numeric_limits<float>::infinity();
  for (std::size_t k = xt.size(); k-- > 0;) {
    const float x = p0.x + (p1.x - p0.x) * static_cast<float>((xt[k].value - xr.lo) / (xr.hi - xr.lo));
    dl->AddLine(ImVec2(x, p0.y), ImVec2(x, p1.y), grid);
    const float tw = ImGui::CalcTextSize(xt[k].label.c_str()).x;
    const float left = std::clamp(x - tw * 0.5f, p0.x - 20.0f, p1.x - tw);
    if (left + tw + 6.0f > next_left) continue;
    dl->AddText(ImVec2(left, p1.y + 2.0f), text, xt[k].label.c_str());
    next_left = left;
  }
  dl->AddRect(p0, p1, IM_COL32(150, 150, 160, 255));
  // "title (x_label)" above the frame, left; the legend goes on the same line, right.
  std::string head = title ? title : "";
  if (x_label) head += std::string(head.empty() ? "" : "  over ") + x_label;
  dl->PushClipRect(ImVec2(p0.x - kMarginLeft_px, p0.y - kMarginTop_px - 2.0f), ImVec2(p1.x, p0.y), true);
  dl->AddText(ImVec2(p0.x - kMarginLeft_px + 2.0f, p0.y - kMarginTop_px - 1.0f), text, head.c_str());
  dl->PopClipRect();
}

// Reserves the widget's space and returns the plotting rectangle inside it.
bool begin_plot(const char* id, ImVec2 size, ImVec2& p0, ImVec2& p1) {
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton(id, ImVec2(std::max(size.x, 80.0f), std::max(size.y, 60.0f)));
  p0 = ImVec2(origin.x + kMarginLeft_px, origin.y + kMarginTop_px);
  p1 = ImVec2(origin.x + std::max(size.x, 80.0f) - kMarginRight_px, origin.y + std::max(size.y, 60.0f) - kMarginBottom_px);
  return p1.x > p0.x + 10.0f && p1.y > p0.y + 10.0f;
}

}  // namespace

void plot_time_series(const char* id, ImVec2 size, const std::vector<TimeSeries>& series, double t0_s, double t1_s,
                      const char* y_label) {
  ImVec2 p0, p1;
  if (!begin_plot(id, size, p0, p1)) return;
  Range xr{t0_s, std::max(t1_s, t0_s + 1e-9)}, yr;
  for (const TimeSeries& s : series)
    for (std::size_t i = 0; i < s.t->size(); ++i)
      if ((*s.t)[i] >= t0_s) yr.add((*s.y)[i]);
  yr.finish();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  draw_axes(dl, p0, p1, xr, yr, y_label, "t [s]");
  dl->PushClipRect(p0, p1, true);
  const float w = p1.x - p0.x, h = p1.y - p0.y;
  auto px = [&](double t, double y) {
    return ImVec2(p0.x + static_cast<float>((t - xr.lo) / (xr.hi - xr.lo)) * w,
                  p1.y - static_cast<float>((y - yr.lo) / (yr.hi - yr.lo)) * h);
  };
  std::vector<ImVec2> line;
  for (const TimeSeries& s : series) {
    // One min/max pair per pixel column, in time order, or one point where the column spans less than
    // a pixel (a smooth stretch: half the segments, each of which llvmpipe pays for); a non-finite
    // sample ends the line.
    line.clear();
    int column = -1;
    double lo = 0.0, hi = 0.0, t_col = 0.0;
    auto flush = [&] {
      if (column < 0) return;
      const ImVec2 a = px(t_col, lo), b = px(t_col, hi);
      if (a.y - b.y < 1.0f) {
        line.push_back(ImVec2(a.x, 0.5f * (a.y + b.y)));
      } else {
        line.push_back(a), line.push_back(b);
      }
    };
    auto draw = [&] {
      draw_curve(dl, line, s.color, 1.5f);
      line.clear();
    };
    for (std::size_t i = 0; i < s.t->size(); ++i) {
      const double t = (*s.t)[i], y = (*s.y)[i];
      if (t < t0_s) continue;
      if (!std::isfinite(y) || !std::isfinite(t)) {
        flush(), draw(), column = -1;
        continue;
      }
      const int col = static_cast<int>((t - xr.lo) / (xr.hi - xr.lo) * w);
      if (col != column) {
        flush();
        column = col, lo = hi = y, t_col = t;
      } else {
        lo = std::min(lo, y), hi = std::max(hi, y);
      }
    }
    flush(), draw();
  }
  dl->PopClipRect();
  // Legend, above the frame on the right, when it fits beside the title (the 3D view and the damping
  // table name the cases in the same colours).
  float legend_w = 0.0f;
  for (const TimeSeries& s : series) legend_w += ImGui::CalcTextSize(s.label.c_str()).x + 18.0f;
  const std::string head = std::string(y_label ? y_label : "") + "  over t [s]";
  if (p0.x - kMarginLeft_px + ImGui::CalcTextSize(head.c_str()).x + 12.0f + legend_w > p1.x) return;
  float x = p1.x;
  const float y = p0.y - kMarginTop_px - 1.0f;
  for (auto it = series.rbegin(); it != series.rend(); ++it) {
    const float tw = ImGui::CalcTextSize(it->label.c_str()).x;
    x -= tw + 18.0f;
    dl->AddRectFilled(ImVec2(x, y + 6.0f), ImVec2(x + 12.0f, y + 9.0f), it->color);
    dl->AddText(ImVec2(x + 15.0f, y), IM_COL32(40, 40, 40, 255), it->label.c_str());
  }
}

void plot_xy(const char* id, ImVec2 size, const std::vector<double>& x, const std::vector<double>& y, ImU32 color,
             const char* title, const char* x_label, const char* y_label) {
  ImVec2 p0, p1;
  if (!begin_plot(id, size, p0, p1)) return;
  Range xr, yr;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) xr.add(x[i]), yr.add(y[i]);
  xr.finish(), yr.finish();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const std::string head = std::string(title ? title : "") + (y_label ? std::string(": ") + y_label : std::string());
  draw_axes(dl, p0, p1, xr, yr, head.c_str(), x_label);
  dl->PushClipRect(p0, p1, true);
  const float w = p1.x - p0.x, h = p1.y - p0.y;
  std::vector<ImVec2> line;
  const std::size_t n = std::min(x.size(), y.size());
  const std::size_t stride = std::max<std::size_t>(1, n / 800);
  for (std::size_t i = 0; i < n; i += stride) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    line.push_back(ImVec2(p0.x + static_cast<float>((x[i] - xr.lo) / (xr.hi - xr.lo)) * w,
                          p1.y - static_cast<float>((y[i] - yr.lo) / (yr.hi - yr.lo)) * h));
  }
  draw_curve(dl, line, color, 1.5f);
  dl->PopClipRect();
}

void plot_bode(const char* id, ImVec2 size, const std::vector<BodeSeries>& series, const char* title) {
  ImVec2 p0, p1;
  if (!begin_plot(id, size, p0, p1)) return;
  Range xr, yr;
  for (const BodeSeries& s : series) {
    for (std::size_t i = 0; i < s.f_hz->size(); ++i) {
      if ((*s.f_hz)[i] > 0.0) xr.add(std::log10((*s.f_hz)[i]));
      if (i < s.measured_dB.size()) yr.add(s.measured_dB[i]);
      if (i < s.model_dB.size()) yr.add(s.model_dB[i]);
    }
  }
  xr.finish(), yr.finish();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  draw_axes(dl, p0, p1, xr, yr, title, "log10 f [Hz]");
  dl->PushClipRect(p0, p1, true);
  const float w = p1.x - p0.x, h = p1.y - p0.y;
  auto curve = [&](const std::vector<double>& f, const std::vector<double>& y, ImU32 color, float thickness) {
    std::vector<ImVec2> line;
    for (std::size_t i = 0; i < f.size() && i < y.size(); ++i) {
      if (!(f[i] > 0.0) || !std::isfinite(y[i])) continue;
      line.push_back(ImVec2(p0.x + static_cast<float>((std::log10(f[i]) - xr.lo) / (xr.hi - xr.lo)) * w,
                            p1.y - static_cast<float>((y[i] - yr.lo) / (yr.hi - yr.lo)) * h));
    }
    draw_curve(dl, line, color, thickness);
  };
  for (const BodeSeries& s : series) {
    curve(*s.f_hz, s.measured_dB, s.color, 1.5f);
    const ImVec4 c = ImGui::ColorConvertU32ToFloat4(s.color);
    curve(*s.f_hz, s.model_dB, ImGui::ColorConvertFloat4ToU32(ImVec4(c.x * 0.5f, c.y * 0.5f, c.z * 0.5f, 1.0f)), 1.0f);
  }
  dl->PopClipRect();
}

}  // namespace phd::gui
