// SPDX-License-Identifier: BSD-3-Clause
// Bounded resources (issue 11 §4) through the real phdlab: runs that cannot fit in memory, too many
// cases and step counts beyond 2^31 are refused up front with exit 2, one line and nothing created; meshes
// are kept in memory only when a scene is drawn (video, snapshot), but every mesh is checked up front (a
// run that draws nothing parses each once: tests/app/bad_input_mesh_test.cc).
#include <sys/stat.h>

#include <string>

#include "tests/app/cli_harness.h"

namespace phd::test {
namespace {

// n distinct masses in the allowed range [0.001, 100] kg: 0.1, 0.2, ...
std::string masses(int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) {
    if (i > 0) s += ',';
    s += std::to_string(1 + i) + "e-1";
  }
  return s + "]";
}

// A copy of the shipped rod (and rod_step.toml beside it, which finds the URDF there) whose mount mesh is
// a regular file that is no mesh at all.
void rod_with_unreadable_mesh(const fs::path& d) {
  fs::create_directories(d / "rig" / "meshes");
  fs::copy_file(shipped("assets/rod/rod.urdf"), d / "rig" / "rod.urdf");
  fs::copy_file(shipped("experiments/rod_step.toml"), d / "rig" / "rod_step.toml");
  for (const auto& e : fs::directory_iterator(shipped("assets/rod/meshes"))) {
    fs::copy_file(e.path(), d / "rig" / "meshes" / e.path().filename());
  }
  fs::remove(d / "rig" / "meshes" / "mount.obj");
  write_file(d / "rig" / "meshes" / "mount.obj", "this is not a mesh\n");
}

TEST(BadInputResources, RefusedUpFront) {
  const BadInput cases[] = {
      // 3.6e10 samples of q, two cases at a time: hundreds of GB, whatever the machine.
      {"rod_memory", "run rod_step --set sim.dt_s=1e-6 --set sim.duration_s=36000 --out o", 2,
       {"rod_step.toml", "needs about", "GB of memory for 6 cases x 36000 s", "available", "sim.duration_s"}, {}},
      // dt 1e-6 s over 3000 s: 3e9 samples, beyond int (and the FRF's transform length).
      {"rod_steps_beyond_int", "run rod_chirp --set sim.dt_s=1e-6 --set sim.duration_s=3000 --out o", 2,
       {"sim.duration_s", "2^31 - 1 samples", "3000000000"}, {}},
      {"rod_too_many_cases", "run rod_chirp --set 'robot.tip_masses_kg=" + masses(300) + "' --out o", 2,
       {"robot.tip_masses_kg", "at most 256 cases", "2 x 300"}, {}},
      {"draco_too_many_cases", "run draco_stand --set 'robot.payloads_kg=" + masses(129) + "' --out o", 2,
       {"robot.payloads_kg", "at most 256 cases"}, {}},
      // 240 cases x 3.6e7 ticks of the eight loop joints' signals: over 1 TB.
      {"draco_memory",
       "run draco_sine_push --set sim.dt_s=1e-4 --set sim.duration_s=3600 --set 'robot.payloads_kg=" + masses(80) +
           "' --out o",
       2, {"draco_sine_push.toml", "needs about", "240 cases x 3600 s", "available"}, {}},
      // Mesh paths are checked up front even when no scene is drawn.
      {"rod_mesh_is_a_folder", "run rig/rod_step.toml --set sim.duration_s=1 --set robot.urdf=rod.urdf --no-figures --out o",
       2, {"mount.obj", "regular file"},
       [](const fs::path& d) {
         rod_with_unreadable_mesh(d);
         fs::remove(d / "rig" / "meshes" / "mount.obj");
         fs::create_directory(d / "rig" / "meshes" / "mount.obj");
       }},
      {"rod_mesh_is_a_fifo", "run rig/rod_step.toml --set sim.duration_s=1 --set robot.urdf=rod.urdf --no-figures --out o",
       2, {"mount.obj", "regular file"},
       [](const fs::path& d) {
         rod_with_unreadable_mesh(d);
         fs::remove(d / "rig" / "meshes" / "mount.obj");
         mkfifo((d / "rig" / "meshes" / "mount.obj").c_str(), 0600);
       }},
      // Drawn: the unreadable mesh is read (before the run) and refused.
      {"rod_unreadable_mesh_drawn", "snapshot rig/rod_step.toml --set sim.duration_s=1 --set robot.urdf=rod.urdf --time 0.5 --out s.png",
       2, {"mount.obj", "cannot read mesh"}, rod_with_unreadable_mesh},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

}  // namespace
}  // namespace phd::test
