// SPDX-License-Identifier: BSD-3-Clause
// "Identify" (rod_identify.h): the batch path's chirp identification of a running session's settings,
// with progress and cancel.
#include "experiments/rod_identify.h"

#include <gtest/gtest.h>

#include <cmath>

#include "experiments/rod_session.h"

namespace phd::exp {
namespace {

std::string resolved(const std::string& name, std::vector<std::string> overrides) {
  RunOptions o;
  o.overrides = std::move(overrides);
  return open_rod_session(resolve_experiment(name), o)->resolved_toml();
}

TEST(RodIdentify, FitsEveryCaseAndReportsProgress) {
  const std::string file = resolved("rod_chirp", {"sim.duration_s=20", "controller.phd.beta=0.25"});
  std::vector<int> seen;
  const auto cases = identify_rod(file, "rod_chirp", [&](int done, int total) {
    EXPECT_EQ(total, 4);
    seen.push_back(done);
    return true;
  });
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3, 4}));
  ASSERT_EQ(cases.size(), 4u);
  EXPECT_EQ(cases[0].name, "phd_m0.66kg");
  const double fn_hz = std::sqrt(20.0 / cases[0].inertia_kgm2) / (2.0 * M_PI);
  EXPECT_NEAR(cases[0].fit.natural_frequency_hz(), fn_hz, 0.05 * fn_hz);
  EXPECT_NEAR(cases[0].fit.zeta(), 0.25 / M_PI, 0.15 * 0.25 / M_PI) << "the live beta, not the file's";
  EXPECT_FALSE(cases[0].frf.f_hz.empty());
  EXPECT_EQ(cases[0].frf.f_hz.size(), cases[0].frf.h.size());
}

TEST(RodIdentify, CancelStopsWithNothingAndAFileWithoutAChirpGetsOne) {
  const std::string file = resolved("rod_chirp", {"sim.duration_s=20"});
  EXPECT_TRUE(identify_rod(file, "rod_chirp", [](int done, int) { return done < 1; }).empty());
  const auto step = identify_rod(resolved("rod_step", {"sim.duration_s=10"}), "rod_step", [](int, int) { return true; });
  EXPECT_FALSE(step.empty());
}

}  // namespace
}  // namespace phd::exp
