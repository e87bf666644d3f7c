// SPDX-License-Identifier: BSD-3-Clause
// The biped layout (issue 15 §2) through the real phdlab: a URDF that does not fit the layout, a layout
// naming what the URDF does not have, a stance outside the joint limits and malformed layout keys are
// refused with exit 2, one line naming the file and the key, nothing created.
#include <string>

#include "tests/app/biped_files.h"

namespace phd::test {
namespace {

const char* kRun = "run other.toml --set sim.duration_s=0.1 --no-figures --out o";

std::function<void(const fs::path&)> other(const std::string& after = "", const std::string& find = "",
                                           const std::string& replace = "") {
  return [=](const fs::path& d) { write_other_biped(d, find.empty() ? "" : edited_other_biped(after, find, replace)); };
}

const std::string kSlide =
    "<link name=\"Antenna\"><inertial><mass value=\"0.1\"/><inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-4\" "
    "iyz=\"0\" izz=\"1e-4\"/></inertial></link><joint name=\"Slide\" type=\"prismatic\"><parent link=\"Pelvis\"/>"
    "<child link=\"Antenna\"/><axis xyz=\"0 0 1\"/><limit lower=\"0\" upper=\"0.1\" effort=\"1\" velocity=\"1\"/>"
    "</joint></robot>";

TEST(BadInputBiped, RefusedUpFront) {
  const BadInput cases[] = {
      {"biped_shipped_torso_name", std::string(kRun) + " --set robot.torso_link=torso", 2,
       {"other.urdf", "robot.torso_link", "no link 'torso'", "it has: Pelvis"}, other()},
      {"biped_missing_joint", std::string(kRun) + " --set robot.joints.left_knee=Knee", 2,
       {"other.urdf", "robot.joints.left_knee", "no joint 'Knee'", "LeftKnee"}, other()},
      {"biped_prismatic_knee", kRun, 2, {"other.urdf", "joint 'LeftKnee' is prismatic", "robot.joints.left_knee"},
       other("<joint name=\"LeftKnee\"", "type=\"revolute\"", "type=\"prismatic\"")},
      {"biped_extra_joint", kRun, 2, {"other.urdf", "prismatic joint 'Slide' is in neither leg", "five revolute joints"},
       other("", "</robot>", kSlide)},
      {"biped_torso_not_root", std::string(kRun) + " --set robot.torso_link=LeftThigh", 2,
       {"other.urdf", "robot.torso_link", "must be the root link"}, other()},
      {"biped_stance_outside_limits", kRun, 2,
       {"other.urdf", "robot.knee_rad = 1.6", "joint 'LeftAnkle' (left_ankle)", "outside its limits [0.95, 1.61]"},
       other("<joint name=\"LeftAnkle\"", "lower=\"0.07\"", "lower=\"0.95\"")},
      {"biped_torso_out_of_reach", std::string(kRun) + " --set robot.torso_height_m=3", 2,
       {"other.urdf", "robot.torso_height_m = 3 m", "out of the stance's reach"}, other()},
      {"biped_no_foot_geometry", kRun, 2,
       {"other.urdf", "right foot 'RightSole' has no collision geometry", "robot.right_foot.toe_m"},
       other("<link name=\"RightSole\"",
             "<collision>\n      <origin xyz=\"0.015 0 -0.064\"/>\n      <geometry><box size=\"0.13 0.04 0.02\"/>"
             "</geometry>\n    </collision>",
             "")},
      {"biped_toe_without_heel", std::string(kRun) + " --set 'robot.left_foot.toe_m=[0.1, 0, -0.07]'", 2,
       {"other.toml", "robot.left_foot.heel_m", "both or neither"}, other()},
      {"biped_zero_sole_normal", std::string(kRun) + " --set 'robot.left_foot.sole_normal=[0, 0, 0]'", 2,
       {"other.toml", "robot.left_foot.sole_normal", "non-zero"}, other()},
      {"biped_armature_three", std::string(kRun) + " --set 'robot.armature_kgm2=[0.1, 0.1, 0.1]'", 2,
       {"other.toml", "robot.armature_kgm2", "1 or 5 numbers"}, other()},
      {"biped_toe_on_the_normal",
       std::string(kRun) + " --set 'robot.left_foot.toe_m=[0, 0, -0.07]' --set 'robot.left_foot.heel_m=[0, 0, -0.08]'", 2,
       {"other.urdf", "left foot 'LeftSole'", "apart along the sole"}, other()},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

}  // namespace
}  // namespace phd::test
