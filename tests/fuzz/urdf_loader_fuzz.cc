// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: the URDF and mesh loader (physics::load_urdf with meshes, and the DRACO layout check).
//
// Input: URDF text, then up to three mesh files, separated by NUL bytes. They are written to a private
// temporary folder as robot.urdf and meshes/fuzz.obj, meshes/fuzz.stl, meshes/fuzz.dae; meshes/ also
// links every shipped mesh (assets/*/meshes/*), so the shipped URDFs load unchanged. Bad input must give
// phd::InputError; any other exception, a crash or a sanitizer report is a finding, and so is a model
// that loads but breaks what robot_model.h promises (the ordering invariant, mesh indices in range).
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "experiments/experiment.h"
#include "physics/draco_robot.h"
#include "physics/errors.h"
#include "physics/robot_model.h"
#include "tests/fuzz/fuzz_input.h"

namespace fs = std::filesystem;

namespace {

const fs::path& work_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("phdlab-urdf-fuzz-" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d / "meshes");
    for (const char* robot : {"rod", "draco"}) {
      const fs::path shipped = fs::path(phd::exp::data_dir()) / "assets" / robot / "meshes";
      for (const auto& e : fs::directory_iterator(shipped)) {
        if (e.path().extension() != ".py") fs::create_symlink(e.path(), d / "meshes" / e.path().filename());
      }
    }
    std::atexit([] { fs::remove_all(work_dir()); });
    return d;
  }();
  return dir;
}

[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "urdf_loader_fuzz: loaded model breaks its invariant: %s\n", what);
  std::abort();
}

void check_mesh(const phd::physics::MeshData& mesh) {
  for (const auto& part : mesh.parts) {
    if (part.normals.size() != part.positions.size()) broken("a mesh part has not one normal per vertex");
    if (part.indices.empty() || part.indices.size() % 3 != 0) broken("a mesh part is not whole triangles");
    for (unsigned i : part.indices) {
      if (i >= part.positions.size()) broken("a mesh index past the part's vertices");
    }
  }
}

// What robot_model.h states about a loaded model.
void check_model(const phd::physics::RobotModel& m) {
  if (m.links.empty() || m.joints.size() != m.links.size() - 1) broken("joints.size() != links.size() - 1");
  if (static_cast<int>(m.dof_joints.size()) != m.num_dofs) broken("dof_joints.size() != num_dofs");
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    const auto& joint = m.joints[j];
    if (joint.child_link != static_cast<int>(j) + 1) broken("joints[j] is not the parent joint of links[j + 1]");
    if (joint.parent_link < 0 || joint.parent_link >= static_cast<int>(j) + 1) broken("joints[j].parent_link >= j + 1");
    if (m.links[j + 1].parent_joint != static_cast<int>(j)) broken("links[j + 1].parent_joint != j");
    if (joint.moves() && (joint.dof_index < 0 || joint.dof_index >= m.num_dofs ||
                          m.dof_joints[joint.dof_index] != static_cast<int>(j))) {
      broken("a moving joint's dof_index does not map back to it");
    }
  }
  for (const auto& link : m.links) {
    for (const auto& v : link.visuals) {
      if (v.geometry.mesh) check_mesh(*v.geometry.mesh);
    }
    for (const auto& c : link.collisions) {
      if (c.geometry.mesh) check_mesh(*c.geometry.mesh);
    }
  }
}

void write_file(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::string> parts = phd::fuzz::split_parts(data, size, 4);
  const fs::path& dir = work_dir();
  const char* mesh_names[] = {"fuzz.obj", "fuzz.stl", "fuzz.dae"};
  for (std::size_t m = 0; m < 3; ++m) {
    const fs::path mesh = dir / "meshes" / mesh_names[m];
    if (m + 1 < parts.size()) {
      write_file(mesh, parts[m + 1]);
    } else {
      fs::remove(mesh);
    }
  }
  const std::string urdf = (dir / "robot.urdf").string();
  write_file(urdf, parts.front());
  try {
    check_model(phd::physics::load_urdf(urdf));
  } catch (const phd::InputError&) {
    // The expected outcome for bad input.
  }
  try {
    check_model(*phd::physics::draco::load(urdf, false));
  } catch (const phd::InputError&) {
  }
  return 0;
}
