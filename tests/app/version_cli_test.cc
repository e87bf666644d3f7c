// SPDX-License-Identifier: BSD-3-Clause
// `phdlab --version` and the "program" entry of summary.json: which phdlab made a result.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>

#include "experiments/build_info.h"
#include "tests/app/cli_harness.h"

namespace phd::test {
namespace {

// The VERSION of project(phdlab VERSION x.y.z) in the top-level CMakeLists.txt.
std::string project_version() {
  const std::string cmake = read_file(shipped("CMakeLists.txt"));
  std::smatch m;
  if (!std::regex_search(cmake, m, std::regex(R"(project\(phdlab VERSION ([0-9.]+))"))) return "(none)";
  return m[1];
}

const std::regex kCommit("[0-9a-f]{40}(-dirty)?|unknown");

TEST(Version, PrintsProjectVersionCommitAndDataFolder) {
  const CliResult r = phdlab_in("", "--version");
  ASSERT_EQ(r.status, 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_match(r.output, m, std::regex(R"(phdlab (\S+) \(commit (\S+)\)\ndata: (.*)\n)"))) << r.output;
  EXPECT_EQ(m[1], project_version());
  EXPECT_EQ(m[2], exp::program_commit());
  EXPECT_TRUE(std::regex_match(m[2].str(), kCommit)) << m[2];
  EXPECT_EQ(m[3], PHDLAB_SOURCE_DATA_DIR);  // the build tree's phdlab reads the source tree
  EXPECT_NE(phdlab_in("", "--version", "PHDLAB_DATA_DIR=/elsewhere").output.find("\ndata: /elsewhere\n"),
            std::string::npos);
}

TEST(Version, EverySummaryNamesTheProgram) {
  const fs::path d = scratch_dir("version_summary");
  const std::string rod_short = std::string(PHDLAB_TEST_DATA_DIR) + "/render/assets/rod_short.toml";
  const CliResult r = phdlab_in(d, "run " + rod_short + " --quiet --no-figures --out o");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json program = nlohmann::json::parse(read_file(d / "o" / "summary.json")).at("program");
  EXPECT_EQ(program.at("name"), "phdlab");
  EXPECT_EQ(program.at("version"), project_version());
  EXPECT_EQ(program.at("commit"), exp::program_commit());
  fs::remove_all(d);
}

}  // namespace
}  // namespace phd::test
