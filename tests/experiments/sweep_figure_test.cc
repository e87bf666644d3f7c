// SPDX-License-Identifier: BSD-3-Clause
// Sweep figures (experiments/sweep_figure.h): one line per controller, theory lines, log axes.
#include "experiments/sweep_figure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <tuple>

#include "physics/errors.h"

namespace phd::exp {
namespace {

// Two points of a log tip-mass axis, a PD and a PHD case each.
SweepTable table() {
  SweepTable t;
  t.columns = {"index", "run_id", "robot.tip_masses_kg", "status", "message", "case", "controller",
               "inertia_kgm2", "law.b_Nms_per_rad", "law.beta", "law.k_Nm_per_rad", "law.type", "zeta_loop"};
  using J = nlohmann::json;
  t.rows = {
      {0, "a", 0.2, "ok", "", "pd_m0.20kg", "pd", 0.075, 0.23, J(), 20.0, "pd", 0.09},
      {0, "a", 0.2, "ok", "", "phd_m0.20kg", "phd", 0.075, J(), 0.3, 20.0, "phd", 0.095},
      {1, "b", 10.0, "ok", "", "pd_m10.00kg", "pd", 2.5, 0.23, J(), 20.0, "pd", 0.016},
      {1, "b", 10.0, "ok", "", "phd_m10.00kg", "phd", 2.5, J(), 0.3, 20.0, "phd", 0.096},
      {2, "c", 20.0, "failed", "diverged", J(), J(), J(), J(), J(), J(), J(), J()},
  };
  return t;
}

TEST(SweepFigure, LinesPerControllerWithTheoryOnLogAxes) {
  SweepSpec spec;
  spec.name = "s";
  SweepAxis axis;
  axis.key = "robot.tip_masses_kg";
  axis.log = true;
  spec.axes = {axis};
  const render::Figure f = sweep_figure(spec, SweepFigure{.metric = "zeta_loop", .axis = "robot.tip_masses_kg", .theory = true}, table());
  ASSERT_EQ(f.axes.size(), 1u);
  const render::Axes& ax = f.axes[0];
  EXPECT_TRUE(ax.x.log);
  EXPECT_TRUE(ax.y.log);
  ASSERT_EQ(ax.series.size(), 4u);  // pd, its theory, phd, its theory (the failed point drawn nowhere)
  EXPECT_EQ(ax.series[0].label, "pd");
  EXPECT_EQ(ax.series[0].x, (std::vector<double>{0.2, 10.0}));
  EXPECT_NEAR(ax.series[1].y[1], 0.23 / (2.0 * std::sqrt(20.0 * 2.5)), 1e-15);
  EXPECT_EQ(ax.series[3].y, (std::vector<double>{0.3 / M_PI, 0.3 / M_PI}));
  EXPECT_EQ(ax.series[1].style, render::Series::Style::Dashed);
  EXPECT_EQ(sweep_figure_stem(SweepFigure{.metric = "fit.zeta_msd", .axis = "robot.tip_masses_kg", .theory = true}), "fit_zeta_msd_over_tip_masses_kg");

  spec.axes[0].log = false;
  const render::Figure lin = sweep_figure(spec, SweepFigure{.metric = "zeta_loop", .axis = "robot.tip_masses_kg", .theory = false}, table());
  EXPECT_FALSE(lin.axes[0].x.log);
  EXPECT_EQ(lin.axes[0].series.size(), 2u) << "no theory lines when not asked";
}

TEST(SweepFigure, TitleAndAxisLabelsAreTheFilesOrTheColumnNames) {
  SweepSpec spec;
  spec.name = "s";
  SweepAxis axis;
  axis.key = "robot.tip_masses_kg";
  spec.axes = {axis};
  const render::Figure plain = sweep_figure(spec, SweepFigure{.metric = "zeta_loop", .axis = "robot.tip_masses_kg"}, table());
  EXPECT_EQ(plain.title, "s: zeta_loop over robot.tip_masses_kg");
  EXPECT_EQ(plain.axes[0].x.label, "robot.tip_masses_kg");
  EXPECT_EQ(plain.axes[0].y.label, "zeta_loop");
  const render::Figure named = sweep_figure(
      spec, SweepFigure{.metric = "zeta_loop", .axis = "robot.tip_masses_kg", .title = "T", .x_label = "tip mass (kg)", .y_label = "ζ"},
      table());
  EXPECT_EQ(named.title, "T");
  EXPECT_EQ(named.axes[0].x.label, "tip mass (kg)");
  EXPECT_EQ(named.axes[0].y.label, "ζ");
}

// A metric or axis that is no number column of the results is refused in one line naming the sweep
// file, the figure's key and the nearest columns, before any figure is drawn (it was left out silently).
TEST(SweepFigure, AMisspeltMetricOrAxisIsRefusedWithTheNearestColumns) {
  SweepSpec spec;
  spec.name = "s";
  spec.path = "my_sweep.toml";
  SweepAxis axis;
  axis.key = "robot.tip_masses_kg";
  spec.axes = {axis};
  const std::string dir = ::testing::TempDir() + "phd_sweep_figure_bad";
  for (const auto& [fig, key, got] : {std::tuple<SweepFigure, std::string, std::string>{
                                          SweepFigure{.metric = "zeta_lop", .axis = "robot.tip_masses_kg", .theory = true}, "figure[0].metric", "zeta_lop"},
                                      std::tuple<SweepFigure, std::string, std::string>{
                                          SweepFigure{.metric = "zeta_loop", .axis = "robot.tip_mass_kg", .theory = true}, "figure[0].axis", "robot.tip_mass_kg"}}) {
    spec.figures = {fig};
    try {
      write_sweep_figures(spec, table(), dir, 1);
      ADD_FAILURE() << "no error for " << key;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      for (const std::string& part : {std::string("my_sweep.toml: ") + key, "'" + got + "'", std::string("closest: ")}) {
        EXPECT_NE(m.find(part), std::string::npos) << part << " not in: " << m;
      }
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/figures")) << "nothing drawn";
  // A sweep with no complete point yet cannot tell: no error.
  SweepTable none = table();
  for (auto& row : none.rows) row[3] = "failed";
  spec.figures = {SweepFigure{.metric = "zeta_lop", .axis = "robot.tip_masses_kg", .theory = true}};
  EXPECT_TRUE(write_sweep_figures(spec, none, dir, 1).empty());
}

}  // namespace
}  // namespace phd::exp
