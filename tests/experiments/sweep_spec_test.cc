// SPDX-License-Identifier: BSD-3-Clause
// Sweep files planned into points (experiments/sweep_spec.h): modes, ranges, repeats, run ids.
#include "experiments/sweep_spec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "tests/experiments/input_error_of.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

std::string write_sweep(const std::string& name, const std::string& text) {
  const fs::path d = fs::path(::testing::TempDir()) / "sweep_spec_test";
  fs::create_directories(d);
  const fs::path p = d / (name + ".toml");
  std::ofstream(p) << text;
  return p.string();
}

const std::string kHead = "kind = \"sweep\"\nbase = \"rod_chirp\"\n[set.sim]\nduration_s = 10.0\n";

TEST(SweepSpec, GridIsCartesianWithTheLastAxisFastest) {
  const SweepSpec s = load_sweep(write_sweep("grid", kHead +
                                                         "[[axis]]\nkey = \"controller.phd.beta\"\nvalues = [0.2, 0.3]\n"
                                                         "[[axis]]\nkey = \"controller.phd.k\"\nvalues = [10, 20.0, 30.0]\n"),
                                 1);
  ASSERT_EQ(s.points.size(), 6u);
  EXPECT_EQ(s.points[0].values, (std::vector<std::string>{"0.2", "10"}));
  EXPECT_EQ(s.points[1].values, (std::vector<std::string>{"0.2", "20.0"}));
  EXPECT_EQ(s.points[3].values, (std::vector<std::string>{"0.3", "10"}));
  // The point is `phdlab run rod_chirp --set ...`: output.timeseries off, [set], then the axes.
  EXPECT_EQ(s.points[4].overrides, (std::vector<std::string>{"output.timeseries=false", "sim.duration_s=10.0",
                                                             "controller.phd.beta=0.3", "controller.phd.k=20.0"}));
  std::set<std::string> ids;
  for (const auto& p : s.points) ids.insert(p.run_id);
  EXPECT_EQ(ids.size(), 6u) << "distinct experiments have distinct run ids";
  EXPECT_NE(s.points[0].resolved_toml.find("beta = 0.2"), std::string::npos) << s.points[0].resolved_toml;
}

TEST(SweepSpec, LogRangeHitsBothEndsAndWrapsArrayKeys) {
  const SweepSpec s = load_sweep(
      write_sweep("log", kHead + "[[axis]]\nkey = \"robot.tip_masses_kg\"\nfrom = 0.2\nto = 10.0\nnum = 5\nscale = \"log\"\n"), 1);
  ASSERT_EQ(s.points.size(), 5u);
  EXPECT_EQ(s.points.front().values[0], "0.2");
  EXPECT_EQ(s.points.back().values[0], "10.0");
  const double mid = std::stod(s.points[2].values[0]);
  EXPECT_NEAR(mid, std::sqrt(0.2 * 10.0), 1e-12);
  EXPECT_EQ(s.points[0].overrides.back(), "robot.tip_masses_kg=[0.2]");
  EXPECT_TRUE(s.axes[0].log);
}

TEST(SweepSpec, ZipPairsTheAxes) {
  const SweepSpec s = load_sweep(write_sweep("zip", "mode = \"zip\"\n" + kHead +
                                                        "[[axis]]\nkey = \"controller.phd.beta\"\nvalues = [0.2, 0.3]\n"
                                                        "[[axis]]\nkey = \"controller.phd.k\"\nfrom = 10.0\nto = 30.0\nnum = 2\n"),
                                 1);
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(s.points[1].values, (std::vector<std::string>{"0.3", "30.0"}));
}

TEST(SweepSpec, RandomIsSeededAndInRange) {
  const std::string text = "mode = \"random\"\nn = 20\nseed = 7\n" + kHead +
                           "[[axis]]\nkey = \"controller.phd.k\"\nfrom = 5.0\nto = 500.0\nscale = \"log\"\n"
                           "[[axis]]\nkey = \"cases.controllers\"\nvalues = [[\"phd\"], [\"pd\", \"phd\"]]\n"
                           "[set.controller.pd]\nb = 0.4\n";
  const SweepSpec a = load_sweep(write_sweep("random_a", text), 2);
  const SweepSpec b = load_sweep(write_sweep("random_b", text), 1);
  ASSERT_EQ(a.points.size(), 20u);
  EXPECT_EQ(manifest_csv(a), manifest_csv(b)) << "same file and seed, same plan (whatever the jobs)";
  std::set<std::string> choices;
  for (const auto& p : a.points) {
    const double k = std::stod(p.values[0]);
    EXPECT_GE(k, 5.0);
    EXPECT_LT(k, 500.0);
    choices.insert(p.values[1]);
  }
  EXPECT_EQ(choices.size(), 2u);
  std::string other = text;
  other.replace(other.find("seed = 7"), 8, "seed = 8");
  EXPECT_NE(manifest_csv(load_sweep(write_sweep("random_c", other), 1)), manifest_csv(a));
}

TEST(SweepSpec, RepeatsTakeDerivedSeeds) {
  const SweepSpec s =
      load_sweep(write_sweep("repeats", "repeats = 3\n" + kHead + "[[axis]]\nkey = \"controller.phd.beta\"\nvalues = [0.2, 0.3]\n"), 1);
  ASSERT_EQ(s.points.size(), 6u);
  EXPECT_EQ(s.points[4].repeat, 1);
  EXPECT_EQ(s.points[4].values[0], "0.3");
  EXPECT_EQ(s.points[4].seed, derived_seed(1, 4));
  EXPECT_EQ(s.points[4].overrides.back(), "seed=" + std::to_string(derived_seed(1, 4)));
  std::set<std::int64_t> seeds;
  for (const auto& p : s.points) seeds.insert(p.seed);
  EXPECT_EQ(seeds.size(), 6u);
  EXPECT_NE(manifest_csv(s).find("index,run_id,controller.phd.beta,repeat,seed\n"), std::string::npos);
  EXPECT_NE(derived_seed(1, 4), derived_seed(2, 4));
}

TEST(SweepSpec, ShippedSweepsPlan) {
  const SweepSpec s = load_sweep("rod_inertia_sweep");
  ASSERT_EQ(s.points.size(), 12u);
  EXPECT_EQ(s.base_kind, "rod");
  EXPECT_EQ(s.points.front().values[0], "0.2");
  EXPECT_EQ(s.points.back().values[0], "10.0");
  EXPECT_EQ(load_sweep("rod_beta_sweep").points.size(), 18u);
  EXPECT_EQ(load_sweep("draco_payload_sweep").base_kind, "draco");
  ASSERT_EQ(s.figures.size(), 2u);
  EXPECT_EQ(s.figures[1].x_label, "tip mass (kg)") << "the shipped figures name their axes in words";
  EXPECT_NE(s.figures[1].y_label.find("(zeta_loop)"), std::string::npos) << "... and the column they draw";
  EXPECT_NE(error_of([] { load_sweep(write_sweep("bad_label", kHead + "[[axis]]\nkey = \"robot.tip_masses_kg\"\nvalues = [0.5]\n" + "[[figure]]\nmetric = \"zeta_frf\"\nx_label = 3\n")); })
                .find("figure[0].x_label"),
            std::string::npos);
}

TEST(SweepSpec, CsvFieldsQuoteOnlyWhenNeeded) {
  EXPECT_EQ(csv_field("0.2"), "0.2");
  EXPECT_EQ(csv_field("[0.0, 2.5]"), "\"[0.0, 2.5]\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
}

TEST(SweepSpec, PointErrorsNameTheSweepThePointAndTheBaseKey) {
  const std::string msg = error_of([] {
    load_sweep(write_sweep("bad_point", kHead + "[[axis]]\nkey = \"excitation.start_s\"\nvalues = [1.0, 2.0, 50.0]\n"), 2);
  });
  EXPECT_NE(msg.find("bad_point.toml: point 2 (excitation.start_s = 50.0)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("rod_chirp.toml: key 'excitation.start_s'"), std::string::npos) << msg;
}

}  // namespace
}  // namespace phd::exp
