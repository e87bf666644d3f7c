// SPDX-License-Identifier: BSD-3-Clause
// The program's version and commit (experiments/build_info.h), as summary.json records them.
#include <gtest/gtest.h>

#include <regex>

#include "experiments/build_info.h"

namespace phd::exp {
namespace {

TEST(BuildInfo, VersionAndCommitAreWellFormed) {
  EXPECT_TRUE(std::regex_match(program_version(), std::regex(R"(\d+\.\d+\.\d+)"))) << program_version();
  EXPECT_TRUE(std::regex_match(program_commit(), std::regex("[0-9a-f]{40}(-dirty)?|unknown"))) << program_commit();
  EXPECT_EQ(program_info().at("version"), program_version());
}

}  // namespace
}  // namespace phd::exp
