// SPDX-License-Identifier: BSD-3-Clause
// `phdlab sweep` end to end (issue 14): a point is `phdlab run BASE --set ...`; kill -9 at any moment,
// then resume, gives the results.csv of an uninterrupted sweep, byte for byte.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "tests/app/cli_harness.h"

namespace phd::test {
namespace {

// Six short points; point 3 (k = 1e9) diverges.
const std::string kSweep =
    "kind = \"sweep\"\nbase = \"rod_chirp\"\n"
    "[set.sim]\nduration_s = 10.0\n[set.robot]\ntip_masses_kg = [0.66]\n[set.controller.pd]\nb = 0.4\n"
    "[[axis]]\nkey = \"controller.phd.k\"\nvalues = [10.0, 15.0, 20.0, 1e9, 30.0, 40.0]\n";

// The folders under runs/ that look complete (not the staging area).
std::vector<fs::path> run_folders(const fs::path& out) {
  std::vector<fs::path> v;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out / "runs", ec)) {
    if (e.path().filename().string()[0] != '.') v.push_back(e.path());
  }
  return v;
}

TEST(SweepCli, PointIsRunWithSets) {
  const fs::path d = scratch_dir("sweep_point");
  write_file(d / "s.toml", kSweep);
  const CliResult r = phdlab_in(d, "sweep run s.toml --out o --index 1 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  const CliResult plain = phdlab_in(d, "run rod_chirp --quiet --no-figures --set output.timeseries=false --set sim.duration_s=10.0 "
                                       "--set 'robot.tip_masses_kg=[0.66]' --set controller.pd.b=0.4 --set controller.phd.k=15.0 --out p");
  ASSERT_EQ(plain.status, 0) << plain.output;
  const auto folders = run_folders(d / "o");
  ASSERT_EQ(folders.size(), 1u);
  EXPECT_EQ(read_file(folders[0] / "summary.json"), read_file(d / "p" / "summary.json"));
  const std::string a = read_file(folders[0] / "experiment.toml"), b = read_file(d / "p" / "experiment.toml");
  EXPECT_EQ(a.substr(a.find("\n\n")), b.substr(b.find("\n\n")));
  EXPECT_NE(r.output.find("1 points, 1 run now"), std::string::npos) << r.output;
}

TEST(SweepCli, FailuresAreReportedAndSetTheExitStatus) {
  const fs::path d = scratch_dir("sweep_fail");
  write_file(d / "s.toml", kSweep);
  const CliResult r = phdlab_in(d, "sweep run s.toml --out o --index 2-3 --quiet");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("sweep point 3 (controller.phd.k = 1e+09) failed (exit 3): simulation failed"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("1 failed"), std::string::npos) << r.output;
  const CliResult again = phdlab_in(d, "sweep run s.toml --out o --index 2-3 --quiet");
  EXPECT_EQ(again.status, 3) << again.output;
  EXPECT_NE(again.output.find("0 run now, 2 complete before, 1 failed"), std::string::npos) << again.output;
}

bool staging_busy(const fs::path& out) {
  std::error_code ec;
  return fs::is_directory(out / "runs" / ".partial", ec) && !fs::is_empty(out / "runs" / ".partial", ec);
}

// Starts `phdlab sweep run` into d/k and kills it with SIGKILL once ready(d/k) holds (or after 30 s).
void run_and_kill_when(const fs::path& d, const std::function<bool(const fs::path&)>& ready) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (chdir(d.c_str()) != 0) _exit(127);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execl(PHDLAB_BIN, PHDLAB_BIN, "sweep", "run", "s.toml", "--out", "k", "--jobs", "2", "--quiet", nullptr);
    _exit(127);
  }
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!ready(d / "k") && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
}

TEST(SweepCli, KillNineThenResumeGivesTheSameResults) {
  const fs::path d = scratch_dir("sweep_kill");
  write_file(d / "s.toml", kSweep);
  const CliResult whole = phdlab_in(d, "sweep run s.toml --out w --quiet");
  ASSERT_EQ(whole.status, 3) << whole.output;  // point 3 fails, the rest complete

  // Killed while the first points are being written, then after one and after three complete points.
  const std::vector<std::function<bool(const fs::path&)>> moments = {
      staging_busy, [](const fs::path& k) { return run_folders(k).size() >= 1; },
      [](const fs::path& k) { return run_folders(k).size() >= 3 && staging_busy(k); }};
  for (const auto& moment : moments) {
    run_and_kill_when(d, moment);
    for (const fs::path& f : run_folders(d / "k")) {  // whatever is visible is complete
      EXPECT_TRUE(fs::exists(f / "status.json")) << f;
      EXPECT_TRUE(fs::exists(f / "experiment.toml")) << f;
    }
    EXPECT_FALSE(fs::exists(d / "k" / "results.csv")) << "killed before the end: nothing collected yet";
  }
  EXPECT_LT(run_folders(d / "k").size(), 6u) << "the last kill came before the sweep's end";
  const CliResult resumed = phdlab_in(d, "sweep run s.toml --out k --quiet");
  EXPECT_EQ(resumed.status, 3) << resumed.output;
  EXPECT_NE(resumed.output.find("complete before"), std::string::npos) << resumed.output;
  EXPECT_EQ(run_folders(d / "k").size(), 6u);
  EXPECT_EQ(read_file(d / "k" / "results.csv"), read_file(d / "w" / "results.csv"));
  EXPECT_EQ(read_file(d / "k" / "manifest.csv"), read_file(d / "w" / "manifest.csv"));
  EXPECT_FALSE(staging_busy(d / "k")) << "the killed runs' staging folders are removed";
  const CliResult collected = phdlab_in(d, "sweep collect k");
  EXPECT_EQ(collected.status, 0) << collected.output;
  EXPECT_EQ(read_file(d / "k" / "results.csv"), read_file(d / "w" / "results.csv"));
}

}  // namespace
}  // namespace phd::test
