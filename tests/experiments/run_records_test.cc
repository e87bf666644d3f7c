// SPDX-License-Identifier: BSD-3-Clause
// RunOptions::records: a rod run's tables kept in memory (what the Python module hands out as numpy
// arrays) hold the rows the files would, and keeping them changes no number of the summary.
#include <gtest/gtest.h>

#include <cstddef>

#include "experiments/experiment.h"

namespace phd::exp {
namespace {

RunOptions no_files(std::vector<std::string> overrides) {
  RunOptions o;
  o.overrides = std::move(overrides);
  o.write_outputs = false;
  o.progress = false;
  o.jobs = 2;
  return o;
}

TEST(RunRecords, RodTablesHoldTheRowsOfTheFilesAndChangeNoNumber) {
  const std::vector<std::string> set = {"sim.duration_s=3.0", "output.decimate=10"};
  RunRecords records;
  RunOptions with = no_files(set);
  with.records = &records;
  const RunOutcome a = run_experiment("rod_chirp", with);
  const RunOutcome b = run_experiment("rod_chirp", no_files(set));
  EXPECT_EQ(a.summary.dump(), b.summary.dump());

  ASSERT_EQ(records.cases.size(), a.summary["cases"].size());
  for (std::size_t i = 0; i < records.cases.size(); ++i) {
    const CaseRecords& c = records.cases[i];
    const auto& s = a.summary["cases"][i];
    EXPECT_EQ(c.name, s["name"]);
    const RecordTable& ts = c.tables.at("timeseries");
    ASSERT_EQ(ts.names.size(), 15u);
    EXPECT_EQ(ts.names[0], "t_s");
    for (const auto& col : ts.columns) EXPECT_EQ(col.size(), 300u);  // every 10th of 3000 ticks
    EXPECT_DOUBLE_EQ(ts.columns[0][1], 0.01);
    EXPECT_EQ(c.tables.at("frf").columns[0].size(), s["frf"]["bins"].get<std::size_t>());
    EXPECT_EQ(c.tables.at("cycles").names.back(), "zeta");
    const RecordTable& loops = c.tables.at("loops");
    ASSERT_FALSE(loops.columns[0].empty());
    EXPECT_EQ(loops.columns[0].back() + 1, static_cast<double>(s["loops"].size()));  // band index of the last loop
  }
}

TEST(RunRecords, NoTimeseriesWhenTheFileWritesNone) {
  RunRecords records;
  RunOptions o = no_files({"sim.duration_s=3.0", "output.timeseries=false", "cases.controllers=[\"phd\"]",
                           "robot.tip_masses_kg=[0.66]"});
  o.records = &records;
  run_experiment("rod_chirp", o);
  ASSERT_EQ(records.cases.size(), 1u);
  EXPECT_FALSE(records.cases[0].tables.count("timeseries"));
  EXPECT_TRUE(records.cases[0].tables.count("frf"));
}

}  // namespace
}  // namespace phd::exp
