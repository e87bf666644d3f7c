// SPDX-License-Identifier: BSD-3-Clause
// Bring your own robot (issue 15) through the real phdlab: a generated 6-joint arm with a mimic finger
// pair run as the rod rig on one joint, and each way a published model goes wrong refused with exit 2,
// one line naming the key or the place, and nothing created.
#include <string>

#include "tests/app/cli_harness.h"
#include "tests/physics/byo_models.h"

namespace phd::test {
namespace {

const char* kExperiment = R"(kind = "rod"
[sim]
duration_s = 1.0
[robot]
urdf = "arm.urdf"
tip_link = "hand"
tip_masses_kg = [0.5]
[reference]
type = "step"
q_des_rad = 0.2
step_rad = 0.3
step_time_s = 0.1
[excitation]
type = "none"
[controller.pd]
k = 40.0
b = 1.0
)";

// arm.urdf (its hand carrying `hand_visual`) and exp.toml in d.
void arm(const fs::path& d, const std::string& hand_visual = "") {
  write_file(d / "arm.urdf", byo::arm6_urdf(hand_visual));
  write_file(d / "exp.toml", kExperiment);
}

std::string mesh_visual(const std::string& uri) { return "<visual><geometry><mesh filename=\"" + uri + "\"/></geometry></visual>"; }

TEST(BadInputByo, RefusedUpFront) {
  const std::string run = "run exp.toml --no-figures --out o ";
  const BadInput cases[] = {
      {"no_joint_named", run, 2, {"exp.toml", "robot.joint", "8 moving joints: j1, j2, j3, j4, j5, j6, finger_joint1, finger_joint2"},
       [](const fs::path& d) { arm(d); }},
      {"unknown_joint", run + "--set robot.joint=j7", 2, {"robot.joint", "no joint 'j7'", "j1, j2"},
       [](const fs::path& d) { arm(d); }},
      {"fixed_joint", run + "--set robot.joint=hand_joint", 2, {"robot.joint", "'hand_joint' is fixed"},
       [](const fs::path& d) { arm(d); }},
      {"prismatic_joint", run + "--set robot.joint=finger_joint1", 2, {"robot.joint", "prismatic"},
       [](const fs::path& d) { arm(d); }},
      {"mimic_joint", run + "--set robot.joint=finger_joint2", 2, {"robot.joint", "follows 'finger_joint1'"},
       [](const fs::path& d) { arm(d); }},
      // j3's limits exclude 0 (a Panda's joint 4 likewise): the set point is the start position.
      {"set_point_outside_limits", run + "--set robot.joint=j3", 2,
       {"reference.q_des_rad", "joint 'j3'", "limits [-2.5, -0.1] rad", "got 0.2"}, [](const fs::path& d) { arm(d); }},
      {"step_outside_limits", run + "--set robot.joint=j2 --set reference.q_des_rad=1.9", 2,
       {"reference.step_rad", "limits [-2, 2] rad", "2.2"}, [](const fs::path& d) { arm(d); }},
      {"locked_outside_limits", run + "--set robot.joint=j2 --set robot.locked_positions_rad.j3=0.5", 2,
       {"robot.locked_positions_rad.j3", "limits [-2.5, -0.1] rad", "got 0.5"}, [](const fs::path& d) { arm(d); }},
      {"locked_mimic", run + "--set robot.joint=j2 --set robot.locked_positions_rad.finger_joint2=0.01", 2,
       {"robot.locked_positions_rad.finger_joint2", "follows joint 'finger_joint1'"}, [](const fs::path& d) { arm(d); }},
      {"locked_unknown", run + "--set robot.joint=j2 --set robot.locked_positions_rad.j9=0.1", 2,
       {"robot.locked_positions_rad.j9", "moving joint's name"}, [](const fs::path& d) { arm(d); }},
      {"tip_on_the_base", run + "--set robot.joint=j2 --set robot.tip_link=l1", 2,
       {"robot.tip_link", "moved by the joint 'j2'", "l2, l3"}, [](const fs::path& d) { arm(d); }},
      {"unphysical_inertia", run + "--set robot.joint=j2", 2,
       {"arm.urdf", "link 'l2'", "ixx=0.0001", "triangle inequality", "robot.repair_inertia = true"},
       [](const fs::path& d) {
         arm(d);
         std::string u = byo::arm6_urdf();
         const auto at = u.find("<inertia ", u.find("<link name=\"l2\">"));
         u.replace(at, u.find("/>", at) + 2 - at, R"(<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="1e-4" ixz="1e-4" iyz="1e-4"/>)");
         write_file(d / "arm.urdf", u);
       }},
      {"package_not_found", run + "--set robot.joint=j2", 2,
       {"link 'hand'", "package://arm_description/meshes/hand.stl", "not found (looked in", "PHDLAB_PACKAGE_PATH",
        "robot.package_path"},
       [](const fs::path& d) { arm(d, mesh_visual("package://arm_description/meshes/hand.stl")); }},
      {"lfs_pointer", run + "--set robot.joint=j2", 2, {"hand.stl", "Git LFS pointer, not the mesh"},
       [](const fs::path& d) {
         arm(d, mesh_visual("meshes/hand.stl"));
         write_file(d / "meshes" / "hand.stl", "version https://git-lfs.github.com/spec/v1\noid sha256:00\nsize 1\n");
       }},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

// The arm runs on j2 with the others locked, a repaired inertia warns once, and a package:// mesh is found
// through robot.package_path and drawn.
TEST(BadInputByo, TheArmRunsOnOneJoint) {
  const fs::path d = scratch_dir("byo_arm_runs");
  arm(d, mesh_visual("package://arm_description/meshes/hand.stl"));
  write_file(d / "pkgs" / "arm_description" / "meshes" / "hand.stl", byo::stl_box({-0.04, -0.06, 0}, {0.04, 0.06, 0.04}, true));
  std::string u = read_file(d / "arm.urdf");
  const auto at = u.find("<inertia ", u.find("<link name=\"l2\">"));
  u.replace(at, u.find("/>", at) + 2 - at, R"(<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="1e-4" ixz="1e-4" iyz="1e-4"/>)");
  write_file(d / "arm.urdf", u);
  const std::string set = "--set robot.joint=j2 --set robot.repair_inertia=true --set 'robot.package_path=[\"pkgs\"]' ";
  const CliResult r = phdlab_in(d, "run exp.toml --quiet --no-figures --out o " + set);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "o" / "summary.json")) << r.output;
  EXPECT_NE(r.output.find("warning: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("link 'l2'"), std::string::npos) << r.output;
  const CliResult s = phdlab_in(d, "snapshot exp.toml --time 0.5 --out s.png " + set);
  EXPECT_EQ(s.status, 0) << s.output;
  EXPECT_TRUE(fs::exists(d / "s.png")) << s.output;
}

// DART's URDF loader takes a URI: an experiment file given by a relative path (so a relative URDF path)
// failed with "DART could not load the URDF".
TEST(BadInputByo, DartControlModelWithARelativeExperimentPath) {
  const fs::path d = scratch_dir("byo_dart_relative");
  const std::string rel = fs::relative(shipped("experiments/draco_stand.toml"), d).string();
  const CliResult r = phdlab_in(d, "run " + rel + " --set sim.duration_s=0.05 --set robot.control_model=dart --quiet --no-figures --out o");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "o" / "summary.json")) << r.output;
}

}  // namespace
}  // namespace phd::test
