// SPDX-License-Identifier: BSD-3-Clause
// Bounded resources: the case limit, the memory estimate and its refusal, 64-bit step counts.
#include "experiments/resources.h"

#include <gtest/gtest.h>

#include <climits>

#include "experiments/config.h"
#include "experiments/rod_experiment.h"
#include "physics/errors.h"

namespace phd::exp {
namespace {

TEST(Resources, FormatsBytesForMessages) {
  EXPECT_EQ(format_bytes(850ull << 20), "850 MB");
  EXPECT_EQ(format_bytes(19ull << 30), "19 GB");
  EXPECT_EQ(format_bytes(3ull << 29), "1.5 GB");
}

TEST(Resources, MemAvailableIsRead) {
  // Every Linux since 3.14 has MemAvailable; the test machine has some memory free.
  EXPECT_GT(available_memory_bytes(), 16ull << 20);
}

TEST(Resources, RefusesARunThatDoesNotFitWithTheEstimateInTheMessage) {
  EXPECT_NO_THROW(check_memory("f.toml", 1ull << 30, 2ull << 30, 4, 60.0, "advice"));
  EXPECT_NO_THROW(check_memory("f.toml", 1ull << 40, 0, 4, 60.0, "advice"));  // unknown: not refused
  try {
    check_memory("f.toml", 19ull << 30, 12ull << 30, 4, 36000.0, "shorten sim.duration_s");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "f.toml: needs about 19 GB of memory for 4 cases x 36000 s, this machine has 12 GB available: "
                 "shorten sim.duration_s");
  }
}

TEST(Resources, CaseCountIsBoundedWithoutOverflow) {
  Config c = Config::load_string("x = 1\n", "f.toml");
  EXPECT_NO_THROW(check_case_count(c, "robot.tip_masses_kg", 2, "cases.controllers", 128, "robot.tip_masses_kg"));
  EXPECT_THROW(check_case_count(c, "robot.tip_masses_kg", 2, "cases.controllers", 129, "robot.tip_masses_kg"), InputError);
  EXPECT_THROW(check_case_count(c, "k", SIZE_MAX / 2, "a", 4, "b"), InputError);  // a x b overflows size_t
  try {
    check_case_count(c, "robot.tip_masses_kg", 2, "cases.controllers", 20000000, "robot.tip_masses_kg");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("robot.tip_masses_kg"), std::string::npos) << m;
    EXPECT_NE(m.find("at most 256 cases"), std::string::npos) << m;
    EXPECT_NE(m.find("2 x 20000000"), std::string::npos) << m;
  }
}

TEST(Resources, RodStepCountIs64BitBeyondInt) {
  RodSpec s;
  s.dt_s = 1e-6;
  s.duration_s = 3000.0;
  EXPECT_EQ(rod_steps(s), 3000000000LL);
  EXPECT_GT(rod_steps(s), static_cast<std::int64_t>(INT_MAX));
  EXPECT_EQ(rod_sample_time(s, 2999999999LL), 2999.999999);
  s.cases.resize(4);
  // Four chirp cases two at a time: 3e9 samples x 56 bytes each running case, far beyond any machine.
  EXPECT_GT(rod_memory_bytes(s, 2, false, 0), 300ull << 30);
}

TEST(Resources, RodEstimateGrowsWithRunningCasesNotWithFinishedOnes) {
  RodSpec s;
  s.duration_s = 3600.0;
  s.cases.resize(4);
  const std::uint64_t two = rod_memory_bytes(s, 2, true, 0), one = rod_memory_bytes(s, 1, true, 0);
  EXPECT_NEAR(static_cast<double>(two - one), 3.6e6 * 56, 1.0);
  // A 1-hour rod_chirp with figures, two cases at a time: under the 600 MB target.
  EXPECT_LT(two, 600ull << 20);
}

}  // namespace
}  // namespace phd::exp
