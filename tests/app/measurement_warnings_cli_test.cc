// SPDX-License-Identifier: BSD-3-Clause
// A rod chirp too short to measure its damping says so: warnings per case in summary.json and on
// stderr, the run otherwise done (exit 0); the shipped 60 s chirp has none (golden outputs).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/app/cli_harness.h"

namespace phd::test {
namespace {

TEST(MeasurementWarnings, AShortChirpWarnsWhichDampingRatiosItCannotMeasure) {
  const fs::path d = scratch_dir("short_chirp_warnings");
  const CliResult r = phdlab_in(d, "run rod_chirp --set sim.duration_s=5 --no-figures --quiet --out o");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("phdlab: warning: pd_m4.56kg: zeta_frf: the resonance's half-power band"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("phdlab: warning: pd_m4.56kg: zeta_loop: from 1 loop near the resonance"), std::string::npos)
      << r.output;
  std::ifstream in(d / "o" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  for (const auto& c : s["cases"]) {
    if (c["name"] != "pd_m4.56kg") continue;
    ASSERT_TRUE(c.contains("warnings")) << c.dump();
    EXPECT_GE(c["warnings"].size(), 2u);
  }
}

}  // namespace
}  // namespace phd::test
