// SPDX-License-Identifier: BSD-3-Clause
// Helpers shared by the physics tests: temporary files and paths to shipped assets.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace phd::test {

inline std::string source_path(const std::string& relative) { return std::string(PHDLAB_SOURCE_DATA_DIR) + "/" + relative; }
inline std::string test_data(const std::string& relative) { return std::string(PHDLAB_TEST_DATA_DIR) + "/" + relative; }

// Writes content to a fresh file under the system temporary directory and returns its path.
inline std::string write_temp(const std::string& name, const std::string& content) {
  // One folder per process, removed when it exits: CTest runs each test as its own process, in parallel,
  // and tests that write the same name with different contents (e.g. rod_dynamics.urdf) would otherwise
  // read each other's files.
  struct Folder {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("phdlab_tests-" + std::to_string(::getpid()));
    Folder() { std::filesystem::create_directories(path); }
    ~Folder() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Folder folder;
  const auto path = folder.path / name;
  std::ofstream(path) << content;
  return path.string();
}

}  // namespace phd::test
