// SPDX-License-Identifier: BSD-3-Clause
// A regular file that is no mesh (issue 15 §3): `phdlab run` parses every mesh once, as the snapshot
// would, so a run that draws nothing refuses it too, with exit 2 naming the file and the link, before
// anything is written. Rows for .stl, .dae and .obj, in a rod (the generated arm's hand) and in a DRACO
// model (the other biped's thigh).
#include <string>

#include "tests/app/biped_files.h"
#include "tests/app/cli_harness.h"
#include "tests/physics/byo_models.h"

namespace phd::test {
namespace {

const char* kArmExperiment = R"(kind = "rod"
[sim]
duration_s = 1.0
[robot]
urdf = "arm.urdf"
joint = "j2"
tip_link = "hand"
tip_masses_kg = [0.5]
[excitation]
type = "none"
[controller.pd]
k = 40.0
b = 1.0
)";

const char* kNotAMesh = "solid? no: this file is not a mesh\n<COLLADA> neither\nv 1 2\n";

// The arm whose hand is drawn from meshes/hand.<ext>, a file of text.
void arm_with_bad_mesh(const fs::path& d, const std::string& ext) {
  write_file(d / "arm.urdf", byo::arm6_urdf("<visual><geometry><mesh filename=\"meshes/hand." + ext + "\"/></geometry></visual>"));
  write_file(d / "meshes" / ("hand." + ext), kNotAMesh);
  write_file(d / "exp.toml", kArmExperiment);
}

// The other biped whose left thigh is drawn from bad/thigh.<ext>, a file of text.
void biped_with_bad_mesh(const fs::path& d, const std::string& ext) {
  write_other_biped(d, edited_other_biped("", shipped("assets/draco") + "/meshes/thigh.obj", "bad/thigh." + ext));
  write_file(d / "bad" / ("thigh." + ext), kNotAMesh);
}

TEST(BadInputMesh, NotAMeshInARodIsRefusedByARunThatDrawsNothing) {
  const std::string rod = "run exp.toml --no-figures --out o";
  const BadInput cases[] = {
      {"rod_not_a_mesh_stl", rod, 2, {"arm.urdf", "link 'hand' <visual>", "meshes/hand.stl", "cannot read mesh"},
       [](const fs::path& d) { arm_with_bad_mesh(d, "stl"); }},
      {"rod_not_a_mesh_dae", rod, 2, {"arm.urdf", "link 'hand' <visual>", "meshes/hand.dae", "cannot read mesh"},
       [](const fs::path& d) { arm_with_bad_mesh(d, "dae"); }},
      {"rod_not_a_mesh_obj", rod, 2, {"arm.urdf", "link 'hand' <visual>", "meshes/hand.obj", "cannot read mesh"},
       [](const fs::path& d) { arm_with_bad_mesh(d, "obj"); }},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

TEST(BadInputMesh, NotAMeshInADracoModelIsRefusedByARunThatDrawsNothing) {
  const std::string draco = "run other.toml --set sim.duration_s=0.05 --no-figures --out o";
  const BadInput cases[] = {
      {"draco_not_a_mesh_stl", draco, 2, {"other.urdf", "link 'LeftThigh' <visual>", "bad/thigh.stl", "cannot read mesh"},
       [](const fs::path& d) { biped_with_bad_mesh(d, "stl"); }},
      {"draco_not_a_mesh_dae", draco, 2, {"other.urdf", "link 'LeftThigh' <visual>", "bad/thigh.dae", "cannot read mesh"},
       [](const fs::path& d) { biped_with_bad_mesh(d, "dae"); }},
      {"draco_not_a_mesh_obj", draco, 2, {"other.urdf", "link 'LeftThigh' <visual>", "bad/thigh.obj", "cannot read mesh"},
       [](const fs::path& d) { biped_with_bad_mesh(d, "obj"); }},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

}  // namespace
}  // namespace phd::test
