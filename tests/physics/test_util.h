// Helpers shared by the physics tests: temporary files and paths to shipped assets.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace phd::test {

inline std::string source_path(const std::string& relative) { return std::string(PHDLAB_SOURCE_DATA_DIR) + "/" + relative; }
inline std::string test_data(const std::string& relative) { return std::string(PHDLAB_TEST_DATA_DIR) + "/" + relative; }

// Writes content to a fresh file under the system temporary directory and returns its path.
inline std::string write_temp(const std::string& name, const std::string& content) {
  const auto dir = std::filesystem::temp_directory_path() / "phdlab_tests";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << content;
  return path.string();
}

}  // namespace phd::test
