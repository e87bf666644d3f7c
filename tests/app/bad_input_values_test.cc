// SPDX-License-Identifier: BSD-3-Clause
// Bad values, bad URDFs and non-regular input files (issue 11, section 2 and the array/number parts of
// section 5): each is refused with exit 2, one line naming the file and the key or element, and nothing
// created. URDFs are generated here: a small rod (boxes, no meshes) and the shipped DRACO with one edit.
#include <sys/stat.h>

#include <regex>

#include "cli_harness.h"

namespace phd::test {
namespace {

// The rod rig's structure (mount, revolute rod_joint, rod, fixed tip) with the given <inertial> of the rod
// and an optional mesh on the tip.
std::string rod_urdf(const std::string& rod_inertial, const std::string& tip_visual = "") {
  return R"(<?xml version="1.0"?>
<robot name="gen_rod">
  <link name="mount"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <joint name="rod_joint" type="revolute">
    <parent link="mount"/><child link="rod"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="30"/>
  </joint>
  <link name="rod">
    )" + rod_inertial + R"(
  </link>
  <joint name="tip_mount" type="fixed"><parent link="rod"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
  <link name="tip">
    <inertial><mass value="0.66"/><inertia ixx="4.62e-4" ixy="0" ixz="0" iyy="5.28e-4" iyz="0" izz="4.62e-4"/></inertial>
    )" + tip_visual + R"(
  </link>
</robot>
)";
}

std::string rod_inertial(const std::string& mass, const std::string& origin = "0.25 0 0",
                         const std::string& ixx = "1.5e-5", const std::string& iyy = "0.00625") {
  return R"(<inertial><origin xyz=")" + origin + R"("/><mass value=")" + mass + R"("/><inertia ixx=")" + ixx +
         R"(" ixy="0" ixz="0" iyy=")" + iyy + R"(" iyz="0" izz="0.00625"/></inertial>)";
}

std::function<void(const fs::path&)> writes(const std::string& name, const std::string& content) {
  return [=](const fs::path& d) { write_file(d / name, content); };
}

// The shipped DRACO URDF with its meshes found by absolute path, then `edit` applied.
std::string draco_urdf(const std::function<std::string(std::string)>& edit) {
  std::string text = read_file(shipped("assets/draco/draco.urdf"));
  text = std::regex_replace(text, std::regex("filename=\"meshes/"), "filename=\"" + shipped("assets/draco/meshes/"));
  return edit(text);
}

// Replaces the first occurrence of `what` after `anchor`.
std::string replace_after(std::string text, const std::string& anchor, const std::string& what, const std::string& with) {
  const size_t a = text.find(anchor);
  const size_t w = text.find(what, a == std::string::npos ? 0 : a);
  if (a == std::string::npos || w == std::string::npos) return "anchor not found: " + anchor;
  return text.replace(w, what.size(), with);
}

void fifo(const fs::path& p) { ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0); }
void sparse(const fs::path& p, std::uintmax_t bytes) {
  std::ofstream(p).put('#');
  fs::resize_file(p, bytes);
}

const std::string kRod = "run rod_chirp --out o --set robot.urdf=$PWD/r.urdf";
const std::string kDraco = "run draco_stand --out o --set robot.urdf=$PWD/d.urdf";

TEST(BadInputValues, MalformedUrdfElementsAreRefusedNamingLinkAndElement) {
  const BadInput cases[] = {
      {"urdf_mass_abc", kRod, 2, {"r.urdf", "link 'rod'", "<inertial><mass value>", "\"abc\""},
       writes("r.urdf", rod_urdf(rod_inertial("abc")))},
      {"urdf_mass_nan", kRod, 2, {"r.urdf", "link 'rod'", "<inertial><mass value>", "\"nan\""},
       writes("r.urdf", rod_urdf(rod_inertial("nan")))},
      {"urdf_origin_nan", kRod, 2, {"r.urdf", "link 'rod'", "<inertial><origin xyz>"},
       writes("r.urdf", rod_urdf(rod_inertial("0.3", "nan 0 0")))},
      {"urdf_inertia_negative", kRod, 2, {"r.urdf", "link 'rod'", "<inertial><inertia ixx>", ">= 0"},
       writes("r.urdf", rod_urdf(rod_inertial("0.3", "0.25 0 0", "-1e-5")))},
      {"urdf_inertia_inf", kRod, 2, {"r.urdf", "link 'rod'", "<inertial><inertia iyy>", "finite"},
       writes("r.urdf", rod_urdf(rod_inertial("0.3", "0.25 0 0", "1.5e-5", "inf")))},
      {"urdf_mass_missing", kRod, 2, {"r.urdf", "link 'rod'", "<mass"},
       writes("r.urdf", rod_urdf("<inertial><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>"))},
      {"draco_mass_abc", kDraco, 2, {"d.urdf", "link 'l_hip_yaw_link'", "<inertial><mass value>"},
       writes("d.urdf", draco_urdf([](std::string t) {
                return replace_after(t, "<link name=\"l_hip_yaw_link\">", "value=\"2.962\"", "value=\"abc\"");
              }))},
      // Massless but with massive children: our loader accepts it, MuJoCo does not (several lines about
      // the MJCF generated from the URDF): one line naming the user's file.
      {"draco_mujoco_refuses", kDraco, 2, {"d.urdf", "mujoco"},
       writes("d.urdf", draco_urdf([](std::string t) {
                t = replace_after(t, "<link name=\"l_hip_yaw_link\">", "value=\"2.962\"", "value=\"0\"");
                return replace_after(t, "<link name=\"l_hip_yaw_link\">",
                                     R"(ixx="0.00602273" ixy="0" ixz="0" iyy="0.00602273" iyz="0" izz="0.00493667")",
                                     R"(ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0")");
              }))},
      {"draco_prismatic_knee", kDraco, 2, {"d.urdf", "joint 'l_knee'", "prismatic", "revolute"},
       writes("d.urdf", draco_urdf([](std::string t) {
                return replace_after(t, "<joint name=\"l_knee\"", "type=\"revolute\"", "type=\"prismatic\"");
              }))},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

TEST(BadInputValues, MeaninglessValuesAreRefused) {
  const BadInput cases[] = {
      {"phd_k_zero", "run rod_chirp --out o --set controller.phd.k=0", 2, {"controller.phd.k", "[0.01, 1e+09]", "got 0"}, {}},
      {"tip_mass_1e300", "run rod_chirp --out o --set robot.tip_masses_kg=[1e300]", 2,
       {"robot.tip_masses_kg[0]", "[0.001, 100]", "got 1e+300"}, {}},
      {"loop_frequency_outside_chirp", "run rod_chirp --out o --set analysis.loop_frequencies_hz=[0.2,1e6]", 2,
       {"analysis.loop_frequencies_hz[1]", "[0.05, 5]"}, {}},
      {"tip_link_fixed_base", "run rod_chirp --out o --set robot.tip_link=mount", 2,
       {"robot.tip_link", "moved by the joint", "rod, tip"}, {}},
      {"chirp_amplitude_zero", "run rod_chirp --out o --set excitation.amplitude_Nm=0", 2, {"excitation.amplitude_Nm"}, {}},
      {"impulse_zero", "run rod_step --out o --set excitation.type=impulse --set excitation.impulse_Nms=0", 2,
       {"excitation.impulse_Nms", "non-zero"}, {}},
      {"payload_negative_index", "run draco_stand --out o --set robot.payloads_kg=[0,-3]", 2,
       {"robot.payloads_kg[1]", "[0, 200]", "got -3"}, {}},
      {"qdd_weight_huge", "run draco_stand --out o --set wbc.qdd_weight=1e300", 2, {"wbc.qdd_weight"}, {}},
      // Array errors name the element; numbers are printed in their shortest form.
      {"mass_index", "run rod_chirp --out o --set robot.tip_masses_kg=[0.66,-4.56]", 2,
       {"robot.tip_masses_kg[1]", "got -4.56"}, {}},
      {"mass_not_a_number", "run rod_chirp --out o --set 'robot.tip_masses_kg=[0.66,\"x\"]'", 2,
       {"robot.tip_masses_kg[1]", "a finite number", "got \"x\""}, {}},
      {"shortest_number", "run rod_chirp --out o --set sim.dt_s=0.3", 2, {"sim.dt_s", "[1e-06, 0.01]", "got 0.3"}, {}},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

TEST(BadInputValues, DuplicateCasesAndUnsafeNamesAreRefused) {
  const std::string evil_controller = read_file(shipped("experiments/rod_chirp.toml"));
  const BadInput cases[] = {
      {"duplicate_masses", "run rod_chirp --out o --set robot.tip_masses_kg=[0.66,4.56,0.66]", 2,
       {"robot.tip_masses_kg[2]", "distinct", "[0]"}, {}},
      {"duplicate_payloads", "run draco_stand --out o --set robot.payloads_kg=[0,0]", 2, {"robot.payloads_kg[1]", "distinct"}, {}},
      {"duplicate_controllers", "run rod_chirp --out o --set 'cases.controllers=[\"phd\",\"pd\",\"phd\"]'", 2,
       {"cases.controllers", "'phd' twice"}, {}},
      {"name_dotdot", "run rod_chirp --out o --set 'name=\"../../etc/evil\"'", 2, {"key 'name'", "../../etc/evil", "letters, digits"}, {}},
      {"name_dot_start", "run rod_chirp --out o --set name=.hidden", 2, {"key 'name'", "not starting with '.'"}, {}},
      {"name_too_long", "run rod_chirp --out o --set name=" + std::string(65, 'a'), 2, {"key 'name'", "1 to 64"}, {}},
      {"name_empty", "run rod_chirp --out o --set 'name=\"\"'", 2, {"key 'name'"}, {}},
      {"controller_name_unsafe", "run $PWD/e.toml --out o", 2, {"e.toml", "controller.a/b", "letters, digits"},
       writes("e.toml", std::regex_replace(evil_controller, std::regex("\\[controller\\.phd\\]"),
                                           "[controller.\"a/b\"]\ntype = \"phd\"") +
                            "\n")},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

TEST(BadInputValues, SetValuesAreOneTomlValueAndIntegersAreNotTruncated) {
  const BadInput cases[] = {
      {"set_newline", "run rod_chirp --out o --set \"$(printf 'sim.duration_s=1\\nsim.dt_s=0.5')\"", 2,
       {"--set", "newline"}, {}},
      {"set_unclosed_array", "run rod_chirp --out o --set 'robot.tip_masses_kg=[1,'", 2,
       {"--set 'robot.tip_masses_kg=[1,'", "not one TOML value"}, {}},
      {"set_two_values", "run rod_chirp --out o --set 'sim.dt_s=0.001 0.002'", 2, {"--set", "not one TOML value"}, {}},
      {"set_bad_key", "run rod_chirp --out o --set 'sim..dt_s=0.001'", 2, {"--set", "dotted key"}, {}},
      {"decimate_2e31", "run rod_chirp --out o --set output.decimate=2147483649", 2,
       {"output.decimate", "[1, 1000000]", "got 2147483649"}, {}},
      {"render_width_2e32", "run rod_chirp --out o --set render.width=4294968576", 2, {"render.width", "[2, 7680]"}, {}},
      {"solver_iterations_huge", "run draco_stand --out o --set sim.solver_iterations=4294967297", 2,
       {"sim.solver_iterations", "[1, 1000]"}, {}},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

TEST(BadInputValues, NonRegularAndOversizedInputFilesAreRefusedBeforeOpening) {
  const BadInput cases[] = {
      {"urdf_dev_zero", "run rod_chirp --out o --set robot.urdf=/dev/zero", 2, {"robot.urdf", "/dev/zero", "regular file"}, {}},
      {"urdf_fifo", kRod, 2, {"r.urdf", "regular file"}, [](const fs::path& d) { fifo(d / "r.urdf"); }},
      {"urdf_folder", kRod, 2, {"r.urdf", "regular file"}, [](const fs::path& d) { fs::create_directory(d / "r.urdf"); }},
      {"urdf_too_big", kRod, 2, {"r.urdf", "16 MiB"}, [](const fs::path& d) { sparse(d / "r.urdf", 17 * 1024 * 1024); }},
      {"experiment_fifo", "run $PWD/e.toml --out o", 2, {"e.toml", "regular file"},
       [](const fs::path& d) { fifo(d / "e.toml"); }},
      {"experiment_too_big", "run $PWD/e.toml --out o", 2, {"e.toml", "1 MiB"},
       [](const fs::path& d) { sparse(d / "e.toml", 2 * 1024 * 1024); }},
      {"mesh_fifo", kRod, 2, {"r.urdf", "link 'tip'", "m.stl", "regular file"},
       [](const fs::path& d) {
         fifo(d / "m.stl");
         write_file(d / "r.urdf", rod_urdf(rod_inertial("0.3"), R"(<visual><geometry><mesh filename="m.stl"/></geometry></visual>)"));
       }},
      {"mesh_dev_zero", kRod, 2, {"r.urdf", "link 'tip'", "/dev/zero", "regular file"},
       writes("r.urdf", rod_urdf(rod_inertial("0.3"), R"(<visual><geometry><mesh filename="/dev/zero"/></geometry></visual>)"))},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

// Masses that printed alike with two decimals (1.001 and 1.004: both "1.00") now name distinct case
// folders, and --jobs does not change a byte.
TEST(BadInputValues, CloseMassesGiveDistinctCaseFoldersWhateverTheJobs) {
  const fs::path d = scratch_dir("close_masses");
  const std::string args =
      "run rod_chirp --quiet --no-figures --set sim.duration_s=20 --set robot.tip_masses_kg=[1.001,1.004] --set "
      "analysis.fit_band_hz=[0.5,4]";
  const CliResult one = phdlab_in(d, args + " --jobs 1 --out j1");
  ASSERT_EQ(one.status, 0) << one.output;
  const CliResult two = phdlab_in(d, args + " --jobs 2 --out j2");
  ASSERT_EQ(two.status, 0) << two.output;
  for (const char* c : {"phd_m1.001kg", "phd_m1.004kg", "pd_m1.001kg", "pd_m1.004kg"}) {
    EXPECT_TRUE(fs::is_directory(d / "j1" / c)) << c;
  }
  const auto t1 = tree(d / "j1"), t2 = tree(d / "j2");
  EXPECT_EQ(t1, t2);
  for (const auto& [rel, kind] : t1) {
    if (kind[0] != 'f') continue;
    EXPECT_EQ(read_file(d / "j1" / rel), read_file(d / "j2" / rel)) << rel;
  }
}

}  // namespace
}  // namespace phd::test
