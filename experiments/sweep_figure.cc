// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/sweep_figure.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "experiments/config.h"
#include "experiments/figure_files.h"
#include "experiments/nearest_names.h"
#include "physics/errors.h"
#include "render/font.h"
#include "render/palette.h"

namespace fs = std::filesystem;

namespace phd::exp {
namespace {


std::optional<double> number_at(const SweepTable& t, const std::vector<nlohmann::json>& row, const std::string& col) {
  const std::size_t c = t.column(col);
  if (c >= row.size() || !row[c].is_number()) return std::nullopt;
  const double v = row[c].get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

std::string text_at(const SweepTable& t, const std::vector<nlohmann::json>& row, const std::string& col) {
  const std::size_t c = t.column(col);
  return c < row.size() && row[c].is_string() ? row[c].get<std::string>() : "";
}

std::string cell_label(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return Config::format_number(v.get<double>());
  return v.dump();
}

// The theory of a case's zeta, when its law has one: PD b / (2 sqrt(k J)), PHD beta / pi.
std::optional<double> theory_zeta(const SweepTable& t, const std::vector<nlohmann::json>& row) {
  const std::string type = text_at(t, row, "law.type");
  if (type == "pd") {
    const auto b = number_at(t, row, "law.b_Nms_per_rad"), k = number_at(t, row, "law.k_Nm_per_rad"),
               J = number_at(t, row, "inertia_kgm2");
    if (b && k && J && *k > 0.0 && *J > 0.0) return *b / (2.0 * std::sqrt(*k * *J));
  }
  if (type == "phd") {
    if (const auto beta = number_at(t, row, "law.beta")) return *beta / M_PI;
  }
  return std::nullopt;
}

// A margin around the data on a log y axis (lines are not drawn on the frame), and the legend in the
// corner with the fewest points under it.
void place_legend_and_range(render::Axes& ax) {
  double ylo = INFINITY, yhi = -INFINITY;
  for (const auto& s : ax.series) {
    for (double y : s.y) {
      ylo = std::min(ylo, y);
      yhi = std::max(yhi, y);
    }
  }
  if (!std::isfinite(ylo)) return;  // no points
  if (ax.y.log) {
    ax.y.min = ylo / 1.25;
    ax.y.max = yhi * 1.25;
  }
  ax.legend_pos = render::least_crowded_corner(ax);
}

}  // namespace

std::string sweep_figure_stem(const SweepFigure& figure) {
  std::string axis = figure.axis.substr(figure.axis.rfind('.') + 1);
  std::string stem = figure.metric + "_over_" + axis;
  std::replace(stem.begin(), stem.end(), '.', '_');
  return stem;
}

namespace {

// A results row's controller law as a hue: the rod's law.type, DRACO's two layers.
render::LawHue law_hue(const SweepTable& table, const std::vector<nlohmann::json>& row) {
  const std::string rod = text_at(table, row, "law.type");
  const std::string acc = text_at(table, row, "law.acceleration.type"), low = text_at(table, row, "law.low_level.type");
  if (low == "mass_dependent") return render::LawHue::kMassDependent;
  if (rod == "phd" || acc == "phd" || low == "phd") return render::LawHue::kPhd;
  if (rod == "pd" || low == "pd") return render::LawHue::kPd;
  return render::LawHue::kOther;
}

}  // namespace

render::Figure sweep_figure(const SweepSpec& spec, const SweepFigure& figure, const SweepTable& table) {
  const auto axis = std::find_if(spec.axes.begin(), spec.axes.end(), [&](const SweepAxis& a) { return a.key == figure.axis; });
  const bool log_x = axis != spec.axes.end() && axis->log;
  const bool zeta = figure.theory && figure.metric.find("zeta") != std::string::npos;
  // controller -> (x, y) and (x, theory), sorted by x.
  std::map<std::string, std::vector<std::pair<double, double>>> measured, theory;
  std::vector<std::string> order;
  std::map<std::string, std::string> law_type;
  // Colours (render/palette.h): a hue per controller by its law, a shade per combination of the other
  // axes' values.
  std::vector<std::string> controllers;
  std::vector<render::LawHue> laws;
  std::map<std::string, std::vector<std::string>> variants;  // controller -> its lines' "others", in order
  std::map<std::string, std::pair<std::string, std::string>> line_of;  // line -> (controller, others)
  for (const auto& row : table.rows) {
    if (text_at(table, row, "status") != "ok") continue;
    // One line per controller and combination of the other axes' values (along a column of the results
    // rather than an axis, one line per controller).
    std::string ctrl = text_at(table, row, "controller");
    std::string others;
    for (const auto& a : spec.axes) {
      if (a.key == figure.axis || axis == spec.axes.end()) continue;
      const std::size_t c = table.column(a.key);
      if (c < row.size()) others += (others.empty() ? "" : ", ") + a.key + " = " + cell_label(row[c]);
    }
    const std::string controller = ctrl;
    if (!others.empty()) ctrl += " (" + others + ")";
    const auto x = number_at(table, row, figure.axis), y = number_at(table, row, figure.metric);
    if (!x || !y) continue;
    if (!measured.count(ctrl)) {
      order.push_back(ctrl);
      line_of[ctrl] = {controller, others};
      if (std::find(controllers.begin(), controllers.end(), controller) == controllers.end()) {
        controllers.push_back(controller);
        laws.push_back(law_hue(table, row));
      }
      variants[controller].push_back(others);
    }
    measured[ctrl].push_back({*x, *y});
    law_type[ctrl] = text_at(table, row, "law.type");
    if (zeta) {
      if (const auto th = theory_zeta(table, row)) theory[ctrl].push_back({*x, *th});
    }
  }
  bool positive = true;
  for (auto* m : {&measured, &theory}) {
    for (auto& [c, pts] : *m) {
      std::sort(pts.begin(), pts.end());
      for (const auto& p : pts) positive = positive && p.second > 0.0;
    }
  }
  render::Figure f;
  f.width_px = 960;
  f.height_px = 640;
  f.title = figure.title.empty() ? spec.name + ": " + figure.metric + " over " + figure.axis : figure.title;
  f.axes.resize(1);
  render::Axes& ax = f.axes[0];
  ax.x.label = figure.x_label.empty() ? figure.axis : figure.x_label;
  ax.x.log = log_x;
  ax.y.label = figure.y_label.empty() ? figure.metric : figure.y_label;
  ax.y.log = log_x && positive;
  const std::vector<std::size_t> hues = render::controller_hues(laws);  // [controllers]
  for (size_t i = 0; i < order.size(); ++i) {
    const auto& [controller, others] = line_of[order[i]];
    const auto& vs = variants[controller];
    const std::size_t hue = hues[static_cast<std::size_t>(std::find(controllers.begin(), controllers.end(), controller) -
                                                          controllers.begin())];
    const std::size_t shade = static_cast<std::size_t>(std::find(vs.begin(), vs.end(), others) - vs.begin());
    const Eigen::Vector4d color = render::case_rgba(hue, render::shade_of(shade, vs.size()));
    render::Series s{order[i], {}, {}, color, 2.0};
    s.marker_px = 6.0;  // the sweep's points, where the line is only drawn between them
    for (const auto& [x, y] : measured[order[i]]) {
      s.x.push_back(x);
      s.y.push_back(y);
    }
    ax.series.push_back(s);
    if (theory.count(order[i])) {
      const bool pd = law_type[order[i]] == "pd";
      render::Series th{order[i] + (pd ? " theory b/(2 sqrt(kJ))" : " theory beta/pi"), {}, {}, color, 1.4,
                        render::Series::Style::Dashed};
      for (const auto& [x, y] : theory[order[i]]) {
        th.x.push_back(x);
        th.y.push_back(y);
      }
      ax.series.push_back(th);
    }
  }
  place_legend_and_range(ax);
  return f;
}

namespace {

// A figure's metric and axis must be numeric columns of the results once a point is complete: a
// misspelt metric would otherwise leave the figure out without a word.
void check_figure_columns(const SweepSpec& spec, const SweepTable& table) {
  std::vector<bool> numeric(table.columns.size(), false);
  bool any_ok = false;
  for (const auto& row : table.rows) {
    if (text_at(table, row, "status") != "ok") continue;
    any_ok = true;
    for (std::size_t c = 0; c < row.size() && c < numeric.size(); ++c) numeric[c] = numeric[c] || row[c].is_number();
  }
  if (!any_ok) return;  // nothing to tell by yet
  for (std::size_t i = 0; i < spec.figures.size(); ++i) {
    for (const auto& [key, name] : {std::pair<std::string, std::string>{"metric", spec.figures[i].metric},
                                    std::pair<std::string, std::string>{"axis", spec.figures[i].axis}}) {
      const std::size_t c = table.column(name);
      if (c < numeric.size() && numeric[c]) continue;
      std::vector<std::string> columns;
      for (std::size_t k = 0; k < numeric.size(); ++k) {
        if (numeric[k] && table.columns[k] != "index") columns.push_back(table.columns[k]);
      }
      std::string closest;
      for (const std::string& near : nearest_names(name, columns, 3)) closest += (closest.empty() ? "" : ", ") + near;
      throw InputError(spec.path + ": figure[" + std::to_string(i) + "]." + key + ": expected one of the " +
                       std::to_string(columns.size()) + " number columns of results.csv (closest: " + closest +
                       "), got '" + name + "'; results.csv is written, no figure drawn");
    }
  }
}

}  // namespace

std::vector<std::string> write_sweep_figures(const SweepSpec& spec, const SweepTable& table, const std::string& dir,
                                             int jobs) {
  std::vector<std::string> stems;
  if (spec.figures.empty()) return stems;
  check_figure_columns(spec, table);
  std::vector<std::pair<std::string, render::Figure>> figures;
  for (const auto& fig : spec.figures) {
    render::Figure f = sweep_figure(spec, fig, table);
    if (f.axes[0].series.empty()) continue;
    figures.emplace_back(sweep_figure_stem(fig), std::move(f));
  }
  if (figures.empty()) return stems;
  const fs::path out = fs::path(dir) / "figures";
  fs::create_directories(out);
  std::vector<FigureFile> files;
  for (auto& [stem, f] : figures) {
    files.push_back({std::move(f), (out / stem).string()});
    stems.push_back(stem);
  }
  write_figure_files(files, render::kDefaultFontPath, jobs);
  return stems;
}

}  // namespace phd::exp
