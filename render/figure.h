// SPDX-License-Identifier: BSD-3-Clause
// Figures for papers and for a live GUI: one pure description (axes, series, labels, legend, linear or
// log axes, subplots), laid out once into a Drawing (pixel-space rectangles, polylines and text), which
// is then rasterised on the CPU (render/figure_raster.h, no GL context) or written as SVG.
//
//   Figure f;  f.rows = 2;  f.axes.resize(2);
//   f.axes[0].x = {"frequency [Hz]", true};  f.axes[0].series.push_back({"PHD", x, y, rgba});
//   Drawing d = layout_figure(f, font);  write_svg("bode.svg", d);  Image img = rasterize_drawing(d, font);
//   write_figure(font, f, "figures/bode");  // both files
//
// Ticks: linear axes at 1, 2 or 5 x 10^k steps (4-8 ticks), limits widened to the ticks around the
// data; log axes at the decades in range (labels 0.1, 1, 10 ...) with minor ticks at 2..9, or at 1, 2
// and 5 x 10^k when fewer than three decades are in range and the axis has room for their labels.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace phd::render {

class Font;

struct Series {
  std::string label;                  // legend entry; empty: not in the legend
  std::vector<double> x, y;           // [n] data units
  Eigen::Vector4d rgba{0.1, 0.3, 0.8, 1.0};
  double width_px = 1.6;
  enum class Style { Solid, Dashed, Dotted } style = Style::Solid;
  double marker_px = 0.0;             // > 0: a filled square this wide at each point inside the plot (sweep points)
};

struct Axis {
  std::string label;                  // with units, e.g. "frequency [Hz]"
  bool log = false;
  std::optional<double> min, max;     // data units; default: from the data, widened to ticks
};

struct Axes {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  bool legend = true;
  enum class LegendPos { TopRight, TopLeft, BottomRight, BottomLeft } legend_pos = LegendPos::TopRight;
  bool grid = true;
};

struct Figure {
  int width_px = 960, height_px = 720;
  std::string title;
  int rows = 1, cols = 1;             // subplots, axes[r * cols + c]
  std::vector<Axes> axes;
  int font_px = 14;
  Eigen::Vector4d background{1.0, 1.0, 1.0, 1.0};
  void validate() const;              // throws std::invalid_argument
};

// The corner of ax with the fewest data points of its series (in the axes' linear or log units, over
// the data's extent): where the legend hides the least. Ties go to the earlier of top right, top left,
// bottom right, bottom left.
Axes::LegendPos least_crowded_corner(const Axes& ax);

// Tick positions (data units) for an axis range; `log`: decades (and minor ticks when asked).
std::vector<double> linear_ticks(double lo, double hi, int target = 6);
std::vector<double> log_ticks(double lo, double hi, bool minor);
std::string tick_label(double value, double step);  // "0.5", "-180", "1e-05" ...

// Pixel-space drawing: y down, origin top-left. Text origin is its baseline start; `vertical` rotates
// it by -90 degrees (reading upwards) about the origin.
struct DrawRect {
  Eigen::AlignedBox2d box;
  Eigen::Vector4d fill{1, 1, 1, 0}, stroke{0, 0, 0, 0};
  double stroke_px = 1.0;
};
struct DrawLine {
  std::vector<Eigen::Vector2d> points;
  Eigen::Vector4d rgba{0, 0, 0, 1};
  double width_px = 1.0;
  Series::Style style = Series::Style::Solid;
  int clip = -1;                      // index into Drawing::clips, -1: none
};
struct DrawText {
  std::string text;
  Eigen::Vector2d origin;
  int size_px = 14;
  bool vertical = false;
  Eigen::Vector4d rgba{0, 0, 0, 1};
  double width_px = 0.0;              // measured advance width
};
using DrawItem2d = std::variant<DrawRect, DrawLine, DrawText>;

struct Drawing {
  int width_px = 0, height_px = 0;
  Eigen::Vector4d background{1, 1, 1, 1};
  std::vector<Eigen::AlignedBox2d> clips;
  std::vector<DrawItem2d> items;      // in drawing order
};

// Lays the figure out with the font's metrics. Series points with non-finite values (or <= 0 on a log
// axis) break the line. Dense series are reduced per pixel column (first, min, max, last), which keeps
// their drawn shape.
Drawing layout_figure(const Figure& figure, Font& font);

// SVG 1.1 text of the drawing (text as <text> in "DejaVu Sans", lines clipped with clipPath).
std::string to_svg(const Drawing& drawing);
// Writes SVG through a partial file beside it and a rename (physics/output_file.h). Throws phd::InputError when it cannot be written.
void write_svg(const std::string& path, const Drawing& drawing);

}  // namespace phd::render
