// SPDX-License-Identifier: BSD-3-Clause
// A relative path given on the command line (--set robot.urdf=...) is the current directory's, as a
// user typing it expects; the resolved experiment.toml records where it was found, so that it runs the
// same from its output folder or anywhere else.
#include <gtest/gtest.h>

#include "tests/app/cli_harness.h"

namespace phd::test {
namespace {

TEST(RelativePaths, ASetUrdfIsTheCurrentDirectorysAndTheResolvedFileRunsAnywhere) {
  const fs::path d = scratch_dir("relative_set");
  fs::create_directories(d / "robot");
  fs::copy(shipped("assets/rod/rod.urdf"), d / "robot" / "rod.urdf");
  fs::copy(shipped("assets/rod/meshes"), d / "robot" / "meshes", fs::copy_options::recursive);
  const std::string args = " --set sim.duration_s=5 --set 'cases.controllers=[\"phd\"]' --no-figures --quiet --out ";
  const CliResult r = phdlab_in(d, "run rod_chirp --set robot.urdf=robot/rod.urdf" + args + "o");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string resolved = read_file(d / "o" / "experiment.toml");
  EXPECT_NE(resolved.find("urdf = \"" + (d / "robot" / "rod.urdf").string() + "\""), std::string::npos) << resolved;

  // The resolved file, run from another folder, gives the same numbers.
  const fs::path elsewhere = scratch_dir("relative_set_elsewhere");
  const CliResult again = phdlab_in(elsewhere, "run '" + (d / "o" / "experiment.toml").string() + "' --no-figures --quiet --out o2");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(read_file(elsewhere / "o2" / "phd_m0.66kg" / "timeseries.csv"), read_file(d / "o" / "phd_m0.66kg" / "timeseries.csv"));

  // Not there: the message says where it looked, the current directory first.
  const CliResult missing = phdlab_in(d, "run rod_chirp --set robot.urdf=robot/none.urdf" + args + "o3");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("looked for " + (d / "robot" / "none.urdf").string() + ", "), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(d / "o3"));
}

TEST(RelativePaths, AFilesOwnRelativeUrdfIsRecordedAbsolute) {
  const fs::path d = scratch_dir("relative_file");
  fs::copy(shipped("assets/rod/rod.urdf"), d / "rod.urdf");
  fs::copy(shipped("assets/rod/meshes"), d / "meshes", fs::copy_options::recursive);
  std::string text = read_file(shipped("experiments/rod_chirp.toml"));
  const std::string from = "urdf = \"assets/rod/rod.urdf\"";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "urdf = \"rod.urdf\"");
  write_file(d / "mine.toml", text);
  const CliResult r = phdlab_in(d, "run mine.toml --set sim.duration_s=5 --no-figures --quiet --out o");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(read_file(d / "o" / "experiment.toml").find("urdf = \"" + (d / "rod.urdf").string() + "\""), std::string::npos);
  // The shipped files' data-folder paths stay as written (their resolved form, and run ids, do not
  // depend on where PHD Lab is installed).
  const CliResult shipped_run = phdlab_in(d, "run rod_chirp --set sim.duration_s=5 --no-figures --quiet --out s");
  ASSERT_EQ(shipped_run.status, 0) << shipped_run.output;
  EXPECT_NE(read_file(d / "s" / "experiment.toml").find("urdf = \"assets/rod/rod.urdf\""), std::string::npos);
}

// A sweep's [set] paths are the sweep file's, wherever the command is run from (a Slurm task's folder).
TEST(RelativePaths, ASweepsSetUrdfIsBesideTheSweepFile) {
  const fs::path d = scratch_dir("relative_sweep");
  fs::create_directories(d / "s");
  fs::copy(shipped("assets/rod/rod.urdf"), d / "s" / "rod.urdf");
  fs::copy(shipped("assets/rod/meshes"), d / "s" / "meshes", fs::copy_options::recursive);
  write_file(d / "s" / "mine_sweep.toml",
             "kind = \"sweep\"\nbase = \"rod_chirp\"\n[set.robot]\nurdf = \"rod.urdf\"\n[set.sim]\nduration_s = 5.0\n"
             "[[axis]]\nkey = \"robot.tip_masses_kg\"\nvalues = [0.5, 1.0]\n");
  const CliResult r = phdlab_in(d, "sweep plan s/mine_sweep.toml");
  EXPECT_EQ(r.status, 0) << r.output;
  const CliResult run = phdlab_in(d, "sweep run s/mine_sweep.toml --out out --quiet --index 1");
  ASSERT_EQ(run.status, 0) << run.output;
  bool found = false;
  for (const auto& e : fs::directory_iterator(d / "out" / "runs")) {
    found = found || read_file(e.path() / "experiment.toml").find("urdf = \"" + (d / "s" / "rod.urdf").string() + "\"") != std::string::npos;
  }
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace phd::test
