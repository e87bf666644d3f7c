// SPDX-License-Identifier: BSD-3-Clause
#include "render/figure.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "physics/errors.h"
#include "physics/output_file.h"
#include "render/font.h"

namespace phd::render {
namespace {

struct AxisMap {
  double lo = 0.0, hi = 1.0;  // data limits
  bool log = false;
  double p0 = 0.0, p1 = 1.0;  // pixels of lo and hi
  double t(double v) const { return log ? std::log10(v) : v; }
  double operator()(double v) const {
    const double a = t(lo), b = t(hi);
    return p0 + (t(v) - a) / (b - a) * (p1 - p0);
  }
};

bool usable(double v, bool log) { return std::isfinite(v) && (!log || v > 0.0); }

std::pair<double, double> data_range(const Axes& ax, bool x_axis) {
  const Axis& a = x_axis ? ax.x : ax.y;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& s : ax.series) {
    const std::vector<double>& v = x_axis ? s.x : s.y;
    for (double d : v) {
      if (usable(d, a.log)) {
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
    }
  }
  if (!(lo <= hi)) {
    lo = a.log ? 1.0 : 0.0;
    hi = a.log ? 10.0 : 1.0;
  }
  // A log y axis is not widened to its ticks as a linear one is: a fifth of a decade above the highest
  // point, so that a resonance peak does not touch the frame.
  if (!x_axis && a.log && lo <= hi && !a.max) hi *= std::pow(10.0, 0.2);
  if (a.min) lo = *a.min;
  if (a.max) hi = *a.max;
  if (hi <= lo) {
    if (a.log) {
      lo /= 2.0;
      hi = lo * 4.0;
    } else {
      const double d = std::max(std::abs(lo) * 0.1, 1e-9);
      lo -= d;
      hi += d;
    }
  }
  return {lo, hi};
}

double nice_step(double lo, double hi, int target) {
  const double raw = (hi - lo) / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * mag >= raw * 0.999) return m * mag;
  }
  return 10.0 * mag;
}

struct AxisTicks {
  std::vector<double> major, minor;
  std::vector<std::string> labels;
};

// `length_px`: the axis's approximate length; `spacing_px`: the least room a label needs along it.
AxisTicks make_ticks(const Axis& a, double& lo, double& hi, double length_px, double spacing_px) {
  AxisTicks t;
  if (a.log) {
    t.major = log_ticks(lo, hi, false);
    t.minor = log_ticks(lo, hi, true);
    // Less than a decade, or fewer than three decades labelled (0.2 .. 10 showed "1" and "10") where the
    // axis has room: ticks at 1, 2 and 5 x 10^k.
    std::vector<double> one_two_five;
    for (double v : t.minor) {
      const double m = v / std::pow(10.0, std::floor(std::log10(v) + 1e-9));
      if (std::abs(m - 1.0) < 1e-6 || std::abs(m - 2.0) < 1e-6 || std::abs(m - 5.0) < 1e-6) one_two_five.push_back(v);
    }
    const bool room = static_cast<double>(one_two_five.size()) * spacing_px <= length_px;
    if (t.major.size() < 2 || (t.major.size() < 3 && room)) t.major = one_two_five;
    for (double v : t.major) t.labels.push_back(tick_label(v, v));
  } else {
    const double step = nice_step(lo, hi, 6);
    if (!a.min) lo = std::floor(lo / step + 1e-9) * step;
    if (!a.max) hi = std::ceil(hi / step - 1e-9) * step;
    t.major = linear_ticks(lo, hi, 6);
    const double s = t.major.size() > 1 ? t.major[1] - t.major[0] : step;
    for (double v : t.major) t.labels.push_back(tick_label(v, s));
  }
  return t;
}

// Pixel-column reduction of a dense polyline: first, min, max, last per column (in x order of arrival).
void reduce_columns(std::vector<Eigen::Vector2d>& pts) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(pts.size() / 8 + 8);
  size_t i = 0;
  while (i < pts.size()) {
    const long col = std::lround(std::floor(pts[i].x()));
    size_t j = i, imin = i, imax = i;
    while (j < pts.size() && std::lround(std::floor(pts[j].x())) == col) {
      if (pts[j].y() < pts[imin].y()) imin = j;
      if (pts[j].y() > pts[imax].y()) imax = j;
      ++j;
    }
    out.push_back(pts[i]);
    if (imin < imax) {
      if (imin != i) out.push_back(pts[imin]);
      if (imax != j - 1) out.push_back(pts[imax]);
    } else {
      if (imax != i) out.push_back(pts[imax]);
      if (imin != j - 1 && imin != imax) out.push_back(pts[imin]);
    }
    if (j - 1 != i) out.push_back(pts[j - 1]);
    i = j;
  }
  pts.swap(out);
}

const Eigen::Vector4d kInk{0.12, 0.12, 0.14, 1.0};
const Eigen::Vector4d kGrid{0.88, 0.89, 0.91, 1.0};
const Eigen::Vector4d kMinorGrid{0.94, 0.945, 0.955, 1.0};

}  // namespace

void Figure::validate() const {
  if (width_px < 64 || height_px < 64 || width_px > 8192 || height_px > 8192) {
    throw std::invalid_argument("Figure: size in [64, 8192] px");
  }
  if (rows < 1 || cols < 1) throw std::invalid_argument("Figure: rows and cols >= 1");
  if (static_cast<int>(axes.size()) > rows * cols) throw std::invalid_argument("Figure: more axes than subplots");
  if (font_px < 6 || font_px > 96) throw std::invalid_argument("Figure: font_px in [6, 96]");
  for (const Axes& a : axes) {
    for (const Series& s : a.series) {
      if (s.x.size() != s.y.size()) throw std::invalid_argument("Figure: series '" + s.label + "' x and y differ in size");
      if (!(s.width_px > 0.0 && s.width_px <= 64.0)) {
        throw std::invalid_argument("Figure: series '" + s.label + "' width_px in (0, 64]");
      }
    }
  }
}

Axes::LegendPos least_crowded_corner(const Axes& ax) {
  auto tx = [&](double x) { return ax.x.log ? std::log(x) : x; };
  auto ty = [&](double y) { return ax.y.log ? std::log(y) : y; };
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  for (const auto& s : ax.series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(tx(s.x[i])) || !std::isfinite(ty(s.y[i]))) continue;
      xlo = std::min(xlo, tx(s.x[i]));
      xhi = std::max(xhi, tx(s.x[i]));
      ylo = std::min(ylo, ty(s.y[i]));
      yhi = std::max(yhi, ty(s.y[i]));
    }
  }
  using Pos = Axes::LegendPos;
  if (!std::isfinite(xlo) || !std::isfinite(ylo)) return Pos::TopRight;
  const Pos corners[] = {Pos::TopRight, Pos::TopLeft, Pos::BottomRight, Pos::BottomLeft};
  std::size_t best = 0, best_count = SIZE_MAX;
  for (std::size_t c = 0; c < 4; ++c) {
    const bool right = c == 0 || c == 2, top = c < 2;
    std::size_t count = 0;
    for (const auto& s : ax.series) {
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        const double u = xhi > xlo ? (tx(s.x[i]) - xlo) / (xhi - xlo) : 0.5;
        const double v = yhi > ylo ? (ty(s.y[i]) - ylo) / (yhi - ylo) : 0.5;
        count += (right ? u > 0.55 : u < 0.45) && (top ? v > 0.6 : v < 0.4);
      }
    }
    if (count < best_count) {
      best = c;
      best_count = count;
    }
  }
  return corners[best];
}

std::vector<double> linear_ticks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!(hi > lo)) return t;
  const double step = nice_step(lo, hi, target);
  // v = k * step computed as an integer count of step / 10^e so decimals come out exact (0.6, not
  // 0.6000000000000001).
  const int e = static_cast<int>(std::floor(std::log10(step) + 1e-9));
  const double scale = std::pow(10.0, -e + 1);  // step * scale is an integer (steps are 1, 2, 2.5, 5 x 10^e)
  const double istep = std::round(step * scale);
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first;; k += 1.0) {
    double v = k * istep / scale;
    if (v > hi + step * 1e-9) break;
    if (std::abs(v) < step * 1e-9) v = 0.0;
    t.push_back(v);
    if (t.size() > 100) break;
  }
  return t;
}

std::vector<double> log_ticks(double lo, double hi, bool minor) {
  std::vector<double> t;
  if (!(lo > 0.0 && hi > lo)) return t;
  const int d0 = static_cast<int>(std::floor(std::log10(lo) + 1e-9)), d1 = static_cast<int>(std::ceil(std::log10(hi) - 1e-9));
  for (int d = d0; d <= d1 && t.size() < 400; ++d) {
    const double base = std::pow(10.0, d);
    for (int m = 1; m <= (minor ? 9 : 1); ++m) {
      const double v = m * base;
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.push_back(v);
    }
  }
  return t;
}

std::string tick_label(double value, double step) {
  char buf[32];
  if (value == 0.0) return "0";
  const double a = std::abs(value);
  if (a >= 1e5 || a < 1e-4) {
    std::snprintf(buf, sizeof buf, "%.0e", value);
    return buf;
  }
  (void)step;
  int decimals = 0;  // fewest decimals that show the value exactly (ticks are round numbers)
  while (decimals < 6) {
    const double scaled = a * std::pow(10.0, decimals);
    if (std::abs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) break;
    ++decimals;
  }
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {  // 0.50 -> 0.5 (a step of 2.5 can need one more digit)
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

Drawing layout_figure(const Figure& fig, Font& font) {
  fig.validate();
  Drawing d;
  d.width_px = fig.width_px;
  d.height_px = fig.height_px;
  d.background = fig.background;
  const int fs = fig.font_px, fs_small = std::max(6, fig.font_px - 2), fs_title = fig.font_px + 2;
  auto text = [&](const std::string& s, double x, double y, int size, double h_anchor, double v_anchor, bool vertical,
                  const Eigen::Vector4d& rgba = kInk) {
    // Anchors: h 0 left / 0.5 centre / 1 right of the advance; v 0 top / 0.5 middle / 1 bottom of the ascender.
    DrawText t;
    t.text = s;
    t.size_px = size;
    t.vertical = vertical;
    t.rgba = rgba;
    t.width_px = font.text_width(s, size);
    const double cap = 0.73 * size;  // DejaVu Sans cap height
    const double along = -h_anchor * t.width_px, across = (1.0 - v_anchor) * cap;
    t.origin = vertical ? Eigen::Vector2d(x + across, y - along) : Eigen::Vector2d(x + along, y + across);
    d.items.emplace_back(t);
  };

  double top = 0.0;
  if (!fig.title.empty()) {
    text(fig.title, fig.width_px * 0.5, 10.0, fs_title, 0.5, 0.0, false);
    top = 10.0 + fs_title * 1.2;
  }
  const double cell_w = double(fig.width_px) / fig.cols, cell_h = (fig.height_px - top) / fig.rows;

  for (size_t ai = 0; ai < fig.axes.size(); ++ai) {
    const Axes& ax = fig.axes[ai];
    const int r = static_cast<int>(ai) / fig.cols, c = static_cast<int>(ai) % fig.cols;
    const double cx0 = c * cell_w, cy0 = top + r * cell_h;
    auto [xlo, xhi] = data_range(ax, true);
    auto [ylo, yhi] = data_range(ax, false);
    // Room for labels, from the cell (the plot box is laid out from the labels): x labels are a few
    // characters wide, y labels a line high.
    const AxisTicks xt = make_ticks(ax.x, xlo, xhi, cell_w - 100.0, 4.0 * fs_small);
    const AxisTicks yt = make_ticks(ax.y, ylo, yhi, cell_h - 70.0, 2.2 * fs_small);
    double ylab_w = 0.0;
    for (const std::string& s : yt.labels) ylab_w = std::max(ylab_w, font.text_width(s, fs_small));

    const double left = cx0 + 12.0 + (ax.y.label.empty() ? 0.0 : fs * 1.3) + ylab_w + 6.0;
    const double right = cx0 + cell_w - 16.0;
    const double ptop = cy0 + 8.0 + (ax.title.empty() ? 0.0 : fs * 1.5);
    const double bottom = cy0 + cell_h - 10.0 - (ax.x.label.empty() ? 0.0 : fs * 1.4) - fs_small * 1.4;
    if (!(right - left > 10.0 && bottom - ptop > 10.0)) throw std::invalid_argument("Figure: subplot too small");
    const AxisMap mx{xlo, xhi, ax.x.log, left, right}, my{ylo, yhi, ax.y.log, bottom, ptop};
    const Eigen::AlignedBox2d box(Eigen::Vector2d(left, ptop), Eigen::Vector2d(right, bottom));
    const int clip = static_cast<int>(d.clips.size());
    d.clips.push_back(box);

    d.items.emplace_back(DrawRect{box, Eigen::Vector4d(1, 1, 1, 1), Eigen::Vector4d(0, 0, 0, 0), 0.0});
    auto line = [&](Eigen::Vector2d a, Eigen::Vector2d b, const Eigen::Vector4d& rgba, double w) {
      DrawLine l;
      l.points = {a, b};
      l.rgba = rgba;
      l.width_px = w;
      d.items.emplace_back(std::move(l));
    };
    if (ax.grid) {
      if (ax.x.log) for (double v : xt.minor) line({mx(v), ptop}, {mx(v), bottom}, kMinorGrid, 1.0);
      if (ax.y.log) for (double v : yt.minor) line({left, my(v)}, {right, my(v)}, kMinorGrid, 1.0);
      for (double v : xt.major) line({mx(v), ptop}, {mx(v), bottom}, kGrid, 1.0);
      for (double v : yt.major) line({left, my(v)}, {right, my(v)}, kGrid, 1.0);
    }
    // Series.
    for (const Series& s : ax.series) {
      DrawLine l;
      l.rgba = s.rgba;
      l.width_px = s.width_px;
      l.style = s.style;
      l.clip = clip;
      auto flush = [&] {
        if (l.points.size() >= 2) {
          if (l.points.size() > 4 * static_cast<size_t>(right - left)) reduce_columns(l.points);
          d.items.emplace_back(l);
        }
        l.points.clear();
      };
      for (size_t i = 0; i < s.x.size(); ++i) {
        if (!usable(s.x[i], ax.x.log) || !usable(s.y[i], ax.y.log)) {
          flush();
          continue;
        }
        l.points.emplace_back(mx(s.x[i]), my(s.y[i]));
      }
      flush();
      if (s.marker_px > 0.0) {
        const double h = 0.5 * s.marker_px;
        for (size_t i = 0; i < s.x.size(); ++i) {
          if (!usable(s.x[i], ax.x.log) || !usable(s.y[i], ax.y.log)) continue;
          const Eigen::Vector2d p(mx(s.x[i]), my(s.y[i]));
          if (!box.contains(p)) continue;  // markers are not clipped: none outside the plot
          d.items.emplace_back(DrawRect{Eigen::AlignedBox2d(p - Eigen::Vector2d(h, h), p + Eigen::Vector2d(h, h)), s.rgba,
                                        Eigen::Vector4d::Zero(), 1.0});
        }
      }
    }
    // Frame, ticks, labels.
    d.items.emplace_back(DrawRect{box, Eigen::Vector4d(0, 0, 0, 0), kInk, 1.0});
    for (double v : xt.major) line({mx(v), bottom}, {mx(v), bottom + 5.0}, kInk, 1.0);
    for (double v : yt.major) line({left - 5.0, my(v)}, {left, my(v)}, kInk, 1.0);
    if (ax.x.log) for (double v : xt.minor) line({mx(v), bottom}, {mx(v), bottom + 3.0}, kInk, 1.0);
    if (ax.y.log) for (double v : yt.minor) line({left - 3.0, my(v)}, {left, my(v)}, kInk, 1.0);
    for (size_t i = 0; i < xt.major.size(); ++i) {  // centred on its tick, but inside the cell (the last one)
      const double half = 0.5 * font.text_width(xt.labels[i], fs_small);
      const double xc = std::min(mx(xt.major[i]), cx0 + cell_w - 2.0 - half);
      text(xt.labels[i], xc, bottom + 8.0, fs_small, 0.5, 0.0, false);
    }
    for (size_t i = 0; i < yt.major.size(); ++i) text(yt.labels[i], left - 8.0, my(yt.major[i]), fs_small, 1.0, 0.5, false);
    if (!ax.x.label.empty()) text(ax.x.label, 0.5 * (left + right), bottom + 10.0 + fs_small * 1.4, fs, 0.5, 0.0, false);
    if (!ax.y.label.empty()) text(ax.y.label, cx0 + 10.0, 0.5 * (ptop + bottom), fs, 0.5, 0.0, true);
    if (!ax.title.empty()) text(ax.title, 0.5 * (left + right), cy0 + 6.0, fs, 0.5, 0.0, false);

    // Legend.
    if (ax.legend) {
      std::vector<const Series*> entries;
      double w = 0.0;
      for (const Series& s : ax.series) {
        if (s.label.empty()) continue;
        entries.push_back(&s);
        w = std::max(w, font.text_width(s.label, fs_small));
      }
      if (!entries.empty()) {
        const double row = fs_small * 1.45, sample = 26.0, pad = 7.0;
        const double lw = pad * 3 + sample + w, lh = pad * 2 + row * entries.size() - (row - fs_small);
        const bool at_right = ax.legend_pos == Axes::LegendPos::TopRight || ax.legend_pos == Axes::LegendPos::BottomRight;
        const bool at_top = ax.legend_pos == Axes::LegendPos::TopRight || ax.legend_pos == Axes::LegendPos::TopLeft;
        const double lx = at_right ? right - 8.0 - lw : left + 8.0, ly = at_top ? ptop + 8.0 : bottom - 8.0 - lh;
        d.items.emplace_back(DrawRect{Eigen::AlignedBox2d(Eigen::Vector2d(lx, ly), Eigen::Vector2d(lx + lw, ly + lh)),
                                      Eigen::Vector4d(1, 1, 1, 0.92), Eigen::Vector4d(0.7, 0.7, 0.72, 1.0), 1.0});
        for (size_t i = 0; i < entries.size(); ++i) {
          const double yc = ly + pad + i * row + fs_small * 0.5;
          DrawLine l;
          l.points = {{lx + pad, yc}, {lx + pad + sample, yc}};
          l.rgba = entries[i]->rgba;
          l.width_px = std::max(entries[i]->width_px, 1.5);
          l.style = entries[i]->style;
          d.items.emplace_back(std::move(l));
          text(entries[i]->label, lx + pad * 2 + sample, yc, fs_small, 0.0, 0.5, false);
        }
      }
    }
  }
  return d;
}

namespace {

std::string svg_color(const Eigen::Vector4d& c) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "rgb(%d,%d,%d)", int(std::lround(std::clamp(c[0], 0.0, 1.0) * 255)),
                int(std::lround(std::clamp(c[1], 0.0, 1.0) * 255)), int(std::lround(std::clamp(c[2], 0.0, 1.0) * 255)));
  return buf;
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    switch (ch) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += ch;
    }
  }
  return o;
}

}  // namespace

std::string to_svg(const Drawing& d) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(2);
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << d.width_px << "\" height=\""
    << d.height_px << "\" viewBox=\"0 0 " << d.width_px << " " << d.height_px << "\">\n<defs>\n";
  for (size_t i = 0; i < d.clips.size(); ++i) {
    const auto& b = d.clips[i];
    o << "<clipPath id=\"c" << i << "\"><rect x=\"" << b.min().x() << "\" y=\"" << b.min().y() << "\" width=\""
      << b.sizes().x() << "\" height=\"" << b.sizes().y() << "\"/></clipPath>\n";
  }
  o << "</defs>\n<rect width=\"100%\" height=\"100%\" fill=\"" << svg_color(d.background) << "\"/>\n";
  for (const DrawItem2d& item : d.items) {
    if (const auto* r = std::get_if<DrawRect>(&item)) {
      o << "<rect x=\"" << r->box.min().x() << "\" y=\"" << r->box.min().y() << "\" width=\"" << r->box.sizes().x()
        << "\" height=\"" << r->box.sizes().y() << "\" fill=\"" << (r->fill[3] > 0 ? svg_color(r->fill) : "none") << "\"";
      if (r->fill[3] > 0 && r->fill[3] < 1) o << " fill-opacity=\"" << r->fill[3] << "\"";
      if (r->stroke[3] > 0) o << " stroke=\"" << svg_color(r->stroke) << "\" stroke-width=\"" << r->stroke_px << "\"";
      o << "/>\n";
    } else if (const auto* l = std::get_if<DrawLine>(&item)) {
      o << "<polyline fill=\"none\" stroke=\"" << svg_color(l->rgba) << "\" stroke-width=\"" << l->width_px
        << "\" stroke-linejoin=\"round\"";
      if (l->style == Series::Style::Dashed) o << " stroke-dasharray=\"" << 4 * l->width_px << "," << 2.5 * l->width_px << "\"";
      if (l->style == Series::Style::Dotted) o << " stroke-dasharray=\"" << l->width_px << "," << 2 * l->width_px << "\"";
      if (l->clip >= 0) o << " clip-path=\"url(#c" << l->clip << ")\"";
      o << " points=\"";
      for (const auto& p : l->points) o << p.x() << "," << p.y() << " ";
      o << "\"/>\n";
    } else if (const auto* t = std::get_if<DrawText>(&item)) {
      o << "<text x=\"" << t->origin.x() << "\" y=\"" << t->origin.y() << "\" font-family=\"DejaVu Sans\" font-size=\""
        << t->size_px << "\" fill=\"" << svg_color(t->rgba) << "\"";
      if (t->vertical) o << " transform=\"rotate(-90 " << t->origin.x() << " " << t->origin.y() << ")\"";
      o << ">" << xml_escape(t->text) << "</text>\n";
    }
  }
  o << "</svg>\n";
  return o.str();
}

void write_svg(const std::string& path, const Drawing& drawing) {
  const std::string partial = partial_path(path);
  {
    std::ofstream f(partial, std::ios::binary);
    if (!f) throw InputError(path + ": cannot write SVG: " + std::strerror(errno));
    f << to_svg(drawing);
    f.close();
    if (!f) {
      std::remove(partial.c_str());
      throw InputError(path + ": cannot write SVG: write failed (disk full?)");
    }
  }
  commit_partial(partial, path, "SVG");
}

}  // namespace phd::render
