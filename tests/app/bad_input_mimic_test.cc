// SPDX-License-Identifier: BSD-3-Clause
// <mimic> joints that follow the rod's joint (issue 15 §1) through the real phdlab: the generated arm with
// a two-jaw gripper (tests/physics/gripper_model.h) runs on the jaw with its followers, and each <mimic>
// the rod cannot honour is refused with exit 2, one line naming the file or key, and nothing created.
#include <string>

#include "tests/app/cli_harness.h"
#include "tests/physics/byo_models.h"
#include "tests/physics/gripper_model.h"

namespace phd::test {
namespace {

const char* kGripperExperiment = R"(kind = "rod"
[sim]
duration_s = 0.5
[robot]
urdf = "arm.urdf"
joint = "jaw_joint"
tip_link = "jaw1"
tip_masses_kg = [0.05]
[reference]
type = "step"
q_des_rad = 0.3
step_rad = 0.02
step_time_s = 0.1
[excitation]
type = "none"
[controller.pd]
k = 0.15
b = 0.002
)";

// arm.urdf (the gripper's text edited: find -> replace, when find is given) and exp.toml in d.
void gripper_arm(const fs::path& d, const std::string& find = "", const std::string& replace = "") {
  std::string g = byo::gripper();
  if (!find.empty()) g.replace(g.find(find), find.size(), replace);
  write_file(d / "arm.urdf", byo::arm6_urdf("", g));
  write_file(d / "exp.toml", kGripperExperiment);
}

TEST(BadInputMimic, RefusedUpFront) {
  const std::string run = "run exp.toml --no-figures --out o ";
  const BadInput cases[] = {
      // A chain is composed to its first master (as MoveIt does); one that comes back on itself is a loop.
      {"mimic_loop", run, 2, {"arm.urdf", "<mimic> chain never reaches a joint that no <mimic> drives", "a loop"},
       [](const fs::path& d) { gripper_arm(d, R"(upper="1" effort="5" velocity="2"/></joint>)",
                                           R"(upper="1" effort="5" velocity="2"/><mimic joint="jaw2_joint"/></joint>)"); }},
      {"mimic_multiplier_zero", run, 2, {"arm.urdf", "joint 'jaw2_joint'", "multiplier=\"0\"", "non-zero multiplier"},
       [](const fs::path& d) { gripper_arm(d, R"(multiplier="-0.8")", R"(multiplier="0")"); }},
      {"mimic_master_missing", run, 2, {"arm.urdf", "joint 'jaw2_joint'", "<mimic joint=\"jaw3_joint\">", "another moving joint"},
       [](const fs::path& d) { gripper_arm(d, R"(<mimic joint="jaw_joint" multiplier="-0.8")", R"(<mimic joint="jaw3_joint" multiplier="-0.8")"); }},
      {"mimic_rk4", run + "--set sim.engine=rk4", 2, {"sim.engine", "jaw2_joint", "follows robot.joint 'jaw_joint'"},
       [](const fs::path& d) { gripper_arm(d); }},
      {"mimic_follower_outside_limits", run, 2,
       {"reference.q_des_rad", "joint 'jaw2_joint'", "multiplier -0.8, offset 0.1", "limits [-0.1, 0.1] rad"},
       [](const fs::path& d) { gripper_arm(d, R"(lower="-1.5" upper="1.5")", R"(lower="-0.1" upper="0.1")"); }},
      {"mimic_follower_locked", run + "--set robot.locked_positions_rad.jaw2_joint=0.1", 2,
       {"robot.locked_positions_rad.jaw2_joint", "follows joint 'jaw_joint'", "robot.joint"},
       [](const fs::path& d) { gripper_arm(d); }},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

// The jaw runs with its two followers; the summary's J is J_eff (the followers' inertia included), and
// the snapshot draws them.
TEST(BadInputMimic, TheGripperRunsWithItsFollowers) {
  const fs::path d = scratch_dir("mimic_gripper_runs");
  gripper_arm(d);
  const CliResult r = phdlab_in(d, "run exp.toml --quiet --no-figures --out o");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string summary = read_file(d / "o" / "summary.json");
  const auto at = summary.find("\"inertia_kgm2\"");
  ASSERT_NE(at, std::string::npos) << summary;
  const double J = std::stod(summary.substr(summary.find(':', at) + 1));
  EXPECT_GT(J, 1e-5);
  EXPECT_LT(J, 1e-3);
  const CliResult s = phdlab_in(d, "snapshot exp.toml --time 0.3 --out s.png");
  EXPECT_EQ(s.status, 0) << s.output;
  EXPECT_TRUE(fs::exists(d / "s.png")) << s.output;
}

}  // namespace
}  // namespace phd::test
