// SPDX-License-Identifier: BSD-3-Clause
// Where the shipped experiments are read from: $PHDLAB_DATA_DIR, an installed <prefix>/share/phdlab
// beside <prefix>/bin, else the source tree.
#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include "experiments/experiment.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

fs::path fresh_prefix(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("phdlab_data_dir_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p / "bin");
  return p;
}

TEST(DataDir, EnvironmentWins) {
  const fs::path p = fresh_prefix("env");
  fs::create_directories(p / "share" / "phdlab" / "experiments");
  EXPECT_EQ(find_data_dir("/my/data", (p / "bin" / "phdlab").string()), "/my/data");
}

TEST(DataDir, InstalledShareBesideBin) {
  const fs::path p = fresh_prefix("installed");
  fs::create_directories(p / "share" / "phdlab" / "experiments");
  EXPECT_EQ(find_data_dir(nullptr, (p / "bin" / "phdlab").string()), (p / "share" / "phdlab").string());
  EXPECT_EQ(find_data_dir("", (p / "bin" / "phdlab").string()), (p / "share" / "phdlab").string());
}

TEST(DataDir, SourceTreeWhenNotInstalled) {
  const fs::path p = fresh_prefix("build_tree");
  fs::create_directories(p / "share" / "phdlab");  // no experiments/ in it: not an installed data root
  EXPECT_EQ(find_data_dir(nullptr, (p / "bin" / "phdlab").string()), PHDLAB_SOURCE_DATA_DIR);
  EXPECT_EQ(find_data_dir(nullptr, ""), PHDLAB_SOURCE_DATA_DIR);
}

}  // namespace
}  // namespace phd::exp
