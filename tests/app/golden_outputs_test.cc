// SPDX-License-Identifier: BSD-3-Clause
// Every shipped experiment's outputs, byte for byte, against those saved before the experiments were
// rebuilt as steppable sessions (issue 12): summary.json, experiment.toml, every CSV and every SVG
// figure, for --jobs 1 and 2. PNGs are left out (llvmpipe's rasteriser may differ across CPUs; the
// SVG is the same drawing), and so are the QP's wall-clock solve times in DRACO summaries.
//
// The expected hashes are tests/app/golden/shipped_outputs.txt; to write them anew from the current
// build (only when an output is meant to change, saying why in the commit):
//   PHDLAB_WRITE_GOLDEN=1 build/bin/app_tests --gtest_filter='GoldenOutputs*'
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "physics/output_file.h"
#include "tests/app/cli_harness.h"

namespace phd::test {
namespace {

const fs::path kGoldenFile = fs::path(PHDLAB_TEST_DATA_DIR) / "app" / "golden" / "shipped_outputs.txt";

// summary.json without the wall-clock fields (they differ between any two runs), and with the program's
// version and commit replaced by fixed words: they change with every commit, not with the results (the
// "program" entry itself stays compared).
std::string normalised_summary(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  if (j.contains("program")) {
    j["program"]["version"] = "<version>";
    j["program"]["commit"] = "<commit>";
  }
  std::function<void(nlohmann::json&)> strip = [&](nlohmann::json& v) {
    if (v.is_object()) {
      v.erase("solve_time_wall_clock_us");
      for (auto& [k, x] : v.items()) strip(x);
    } else if (v.is_array()) {
      for (auto& x : v) strip(x);
    }
  };
  strip(j);
  return j.dump(1);
}

// relative path -> "size hash" of every compared output of a run folder.
std::map<std::string, std::string> fingerprints(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    const std::string ext = e.path().extension().string();
    if (ext != ".csv" && ext != ".svg" && rel != "summary.json" && rel != "experiment.toml") continue;
    std::string bytes = read_file(e.path());
    if (rel == "summary.json") bytes = normalised_summary(bytes);
    if (rel == "experiment.toml") bytes = bytes.substr(bytes.find("\n\n"));  // after the "# Source: <path>" lines
    out[rel] = std::to_string(bytes.size()) + " " + hex_hash(bytes);
  }
  return out;
}

std::map<std::string, std::string> read_golden(const std::string& experiment) {
  std::map<std::string, std::string> out;
  std::istringstream in(read_file(kGoldenFile));
  for (std::string name, rel, size, hash; in >> name >> rel >> size >> hash;) {
    if (name == experiment) out[rel] = size + " " + hash;
  }
  return out;
}

void write_golden(const std::string& experiment, const std::map<std::string, std::string>& prints) {
  std::string kept;
  std::istringstream in(read_file(kGoldenFile));
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(experiment + " ", 0) != 0 && !line.empty()) kept += line + "\n";
  }
  for (const auto& [rel, print] : prints) kept += experiment + " " + rel + " " + print + "\n";
  write_file(kGoldenFile, kept);
}

class GoldenOutputs : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenOutputs, SameBytesAsBeforeForJobsOneAndTwo) {
  const std::string experiment = GetParam();
  const fs::path d = scratch_dir("golden_" + experiment);
  std::map<std::string, std::string> first;
  for (const char* jobs : {"2", "1"}) {
    const CliResult r = phdlab_in(d, "run " + experiment + " --quiet --jobs " + jobs + " --out j" + jobs);
    ASSERT_EQ(r.status, 0) << r.output;
    const auto prints = fingerprints(d / (std::string("j") + jobs));
    if (first.empty()) first = prints;
    EXPECT_EQ(prints, first) << "--jobs " << jobs << " differs from --jobs 2";
  }
  if (std::getenv("PHDLAB_WRITE_GOLDEN") != nullptr) {
    write_golden(experiment, first);
    GTEST_SKIP() << "wrote " << kGoldenFile;
  }
  const auto golden = read_golden(experiment);
  ASSERT_FALSE(golden.empty()) << "no saved outputs for " << experiment << " in " << kGoldenFile;
  for (const auto& [rel, print] : golden) {
    const auto it = first.find(rel);
    if (it == first.end()) {
      ADD_FAILURE() << experiment << ": " << rel << " is no longer written";
    } else {
      EXPECT_EQ(it->second, print) << experiment << ": " << rel << " differs from the saved output";
    }
  }
  for (const auto& [rel, print] : first) EXPECT_TRUE(golden.count(rel)) << experiment << ": new output " << rel;
  fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(Shipped, GoldenOutputs,
                         ::testing::Values("rod_chirp", "rod_step", "rod_hardware", "draco_stand", "draco_sine_push",
                                           "draco_hip_impulse"));

}  // namespace
}  // namespace phd::test
