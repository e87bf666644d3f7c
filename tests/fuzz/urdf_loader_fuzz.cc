// libFuzzer target: the URDF and mesh loader (physics::load_urdf with meshes, and the DRACO layout check).
//
// Input: URDF text, then up to three mesh files, separated by NUL bytes. They are written to a private
// temporary folder as robot.urdf and meshes/fuzz.obj, meshes/fuzz.stl, meshes/fuzz.dae; meshes/ also
// links every shipped mesh (assets/*/meshes/*), so the shipped URDFs load unchanged. Bad input must give
// phd::InputError; any other exception, a crash or a sanitizer report is a finding.
#include <unistd.h>

#include <cstddef>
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
    phd::physics::load_urdf(urdf);
  } catch (const phd::InputError&) {
    // The expected outcome for bad input.
  }
  try {
    phd::physics::draco::load(urdf, false);
  } catch (const phd::InputError&) {
  }
  return 0;
}
