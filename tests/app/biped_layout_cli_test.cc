// SPDX-License-Identifier: BSD-3-Clause
// Issue 15 §2 through the real phdlab: the other biped (other names, pitched ankle frames, box feet;
// tests/physics/other_biped.h) balances in draco_stand by configuration alone, as the shipped one does.
#include <nlohmann/json.hpp>

#include "tests/app/biped_files.h"

namespace phd::test {
namespace {

TEST(BipedLayoutCli, OtherBipedStandsLikeTheShippedOne) {
  const fs::path d = scratch_dir("biped_layout_stand");
  write_other_biped(d);
  const std::string common = " --set sim.duration_s=1 --set 'cases.controllers=[\"phd_phd\"]' --no-figures --quiet";
  const CliResult other = phdlab_in(d, "run other.toml --out other" + common);
  ASSERT_EQ(other.status, 0) << other.output;
  const CliResult ref = phdlab_in(d, "run draco_stand --out ref" + common);
  ASSERT_EQ(ref.status, 0) << ref.output;
  const auto o = nlohmann::json::parse(read_file(d / "other" / "summary.json"))["cases"][0];
  const auto r = nlohmann::json::parse(read_file(d / "ref" / "summary.json"))["cases"][0];
  EXPECT_FALSE(o["fell"].get<bool>());
  EXPECT_TRUE(o["balance"]["ok"].get<bool>()) << o["balance"].dump(1);
  for (const char* k : {"torso_height_target_m", "com_height_target_m"}) {
    EXPECT_NEAR(o["balance"][k].get<double>(), r["balance"][k].get<double>(), 1e-9) << k;
  }
  // Box feet instead of the shipped spheres: close, not equal.
  EXPECT_LT(o["balance"]["max_foot_tilt_deg"].get<double>(), 0.2);
  EXPECT_LT(o["balance"]["max_foot_slip_m"].get<double>(), 1e-3);
  EXPECT_LT(o["balance"]["max_torso_height_error_m"].get<double>(), 1e-3);
  std::printf("1 s phd_phd: other biped foot tilt %.4f deg, slip %.3f mm; shipped %.4f deg, %.3f mm\n",
              o["balance"]["max_foot_tilt_deg"].get<double>(), 1e3 * o["balance"]["max_foot_slip_m"].get<double>(),
              r["balance"]["max_foot_tilt_deg"].get<double>(), 1e3 * r["balance"]["max_foot_slip_m"].get<double>());
  fs::remove_all(d);
}

}  // namespace
}  // namespace phd::test
