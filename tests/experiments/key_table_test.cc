// SPDX-License-Identifier: BSD-3-Clause
// Key tables: one declaration per key gives the reader its default, range and choices.
#include "experiments/key_table.h"

#include <gtest/gtest.h>

#include <sstream>

#include "experiments/config.h"
#include "physics/errors.h"

namespace phd::exp {
namespace {

const KeyTable& table() {
  static const KeyTable t("test", {
      {.key = "sim.dt_s", .type = KeyType::kNumber, .def = 1e-3, .min = 1e-6, .max = 1e-2, .unit = "s",
       .description = "time step"},
      {.key = "sim.duration_s", .type = KeyType::kNumber, .def = 60.0, .min = 0.0, .min_open = true, .unit = "s",
       .description = "length"},
      {.key = "controller.<name>.beta", .type = KeyType::kNumber, .def = 0.3, .min = 0.0, .max = 1.0, .max_open = true,
       .description = "hysteretic damping"},
      {.key = "controller.<name>.b", .type = KeyType::kNumberOrChoice, .def = std::string("match"), .min = 0.0,
       .max = 1e4, .choices = {"match"}, .unit = "N m s/rad", .description = "PD damping"},
      {.key = "robot.tip_masses_kg", .type = KeyType::kNumbers, .def = std::vector<double>{0.66, 4.56}, .min = 1e-3,
       .max = 100.0, .unit = "kg", .description = "one case per mass", .min_items = 1, .distinct = true},
      {.key = "reference.step_time_s", .type = KeyType::kNumber, .def = 0.5, .min = 0.0, .unit = "s",
       .description = "step time", .range_note = "<= sim.duration_s"},
      {.key = "output.decimate", .type = KeyType::kInteger, .def = std::int64_t{1}, .min = 1, .max = 1e6,
       .description = "every n-th row"},
      {.key = "sim.engine", .type = KeyType::kChoice, .def = std::string("bullet"), .choices = {"bullet", "rk4"},
       .description = "integrator"},
  });
  return t;
}

std::string error_of(const std::string& toml, const std::function<void(Config&)>& read) {
  try {
    Config c = Config::load_string(toml, "t.toml");
    read(c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(KeyTable, MatchesNamedSegments) {
  EXPECT_TRUE(key_matches("controller.<name>.beta", "controller.phd.beta"));
  EXPECT_FALSE(key_matches("controller.<name>.beta", "controller.beta"));
  EXPECT_FALSE(key_matches("controller.<name>.beta", "controller.phd.beta.x"));
  EXPECT_EQ(&table().at("controller.my_law.beta"), &table().keys()[2]);
  EXPECT_EQ(table().find("controller.phd.k"), nullptr);
  EXPECT_THROW(table().at("nope"), std::logic_error);
}

TEST(KeyTable, DescribesRanges) {
  EXPECT_EQ(table().at("sim.dt_s").range_text(), "[1e-06, 0.01]");
  EXPECT_EQ(table().at("sim.duration_s").range_text(), "> 0");
  EXPECT_EQ(table().at("controller.x.beta").range_text(), "[0, 1)");
  EXPECT_EQ(table().at("controller.x.b").range_text(), "[0, 10000] or \"match\"");
  EXPECT_EQ(table().at("reference.step_time_s").range_text(), ">= 0; <= sim.duration_s");
  EXPECT_EQ(table().at("sim.engine").range_text(), "\"bullet\", \"rk4\"");
  EXPECT_EQ(table().at("sim.dt_s").default_text(), "0.001");
  EXPECT_EQ(table().at("sim.duration_s").default_text(), "60.0");
  EXPECT_EQ(table().at("robot.tip_masses_kg").default_text(), "[0.66, 4.56]");
  const std::string text = table().to_text();
  EXPECT_NE(text.find("sim.dt_s"), std::string::npos);
  EXPECT_NE(text.find("hysteretic damping"), std::string::npos);
  // Long cells continue on indented lines: every line fits a wide terminal and every row starts with
  // its key (what scripts split on), continuation lines with a space.
  std::istringstream lines(text);
  std::size_t keys = 0;
  for (std::string line; std::getline(lines, line);) {
    EXPECT_LE(line.size(), 180u) << line;
    if (!line.empty() && line[0] != ' ') ++keys;
  }
  EXPECT_EQ(keys, table().keys().size() + 1) << "the header and one row per key";
}

TEST(KeyTable, ConfigReadsThroughTheTable) {
  Config c = Config::load_string("[sim]\ndt_s = 2e-3\n[controller.phd]\nbeta = 0.2\n", "t.toml");
  EXPECT_EQ(c.number(table(), "sim.dt_s"), 2e-3);
  EXPECT_EQ(c.number(table(), "sim.duration_s"), 60.0);  // the table's default
  EXPECT_EQ(c.number(table(), "controller.phd.beta"), 0.2);
  EXPECT_EQ(std::get<std::string>(c.number_or_word(table(), "controller.pd.b")), "match");
  EXPECT_EQ(c.numbers(table(), "robot.tip_masses_kg"), (std::vector<double>{0.66, 4.56}));
  EXPECT_EQ(c.integer(table(), "output.decimate"), 1);
  EXPECT_EQ(c.text(table(), "sim.engine"), "bullet");
  EXPECT_NE(c.resolved_toml().find("duration_s = 60.0"), std::string::npos) << c.resolved_toml();
  EXPECT_THROW(c.number(table(), "sim.engine"), std::logic_error) << "read as another type: a reader bug";
}

TEST(KeyTable, TheTablesRangeIsTheOneEnforced) {
  const auto number = [](const std::string& key) { return [key](Config& c) { c.number(table(), key); }; };
  EXPECT_NE(error_of("[sim]\ndt_s = 0.1\n", number("sim.dt_s")).find("key 'sim.dt_s': expected a number in [1e-06, 0.01], got 0.1"),
            std::string::npos);
  EXPECT_EQ(error_of("[sim]\ndt_s = 0.01\n", number("sim.dt_s")), "");
  EXPECT_NE(error_of("[sim]\nduration_s = 0.0\n", number("sim.duration_s")).find("expected a number > 0"), std::string::npos);
  EXPECT_NE(error_of("[controller.phd]\nbeta = 1.0\n", number("controller.phd.beta")).find("[0, 1)"), std::string::npos);
  EXPECT_NE(error_of("[robot]\ntip_masses_kg = [1.0, -2.0]\n",
                     [](Config& c) { c.numbers(table(), "robot.tip_masses_kg"); })
                .find("'robot.tip_masses_kg[1]'"),
            std::string::npos);
  EXPECT_NE(error_of("[robot]\ntip_masses_kg = [1.0, 1.0]\n", [](Config& c) { c.numbers(table(), "robot.tip_masses_kg"); })
                .find("distinct values (1 is also at [0]"),
            std::string::npos);
  EXPECT_NE(error_of("[controller.pd]\nb = \"auto\"\n", [](Config& c) { c.number_or_word(table(), "controller.pd.b"); })
                .find("expected a number [0, 10000] or \"match\""),
            std::string::npos);
  EXPECT_NE(error_of("[output]\ndecimate = 0\n", [](Config& c) { c.integer(table(), "output.decimate"); }).find("decimate"),
            std::string::npos);
  // A bound set by another key narrows the table's range for this read.
  EXPECT_NE(error_of("[reference]\nstep_time_s = 5.0\n",
                     [](Config& c) { c.number(table(), "reference.step_time_s", {.max = 2.0}); })
                .find("[0, 2]"),
            std::string::npos);
}

}  // namespace
}  // namespace phd::exp
