// SPDX-License-Identifier: BSD-3-Clause
// Output paths, options and signals as a hostile user meets them (issue 11, sections 1 and 3): every
// refused case exits 2 with one line and leaves its folder exactly as it was.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <csignal>
#include <thread>

#include "tests/app/cli_harness.h"

namespace phd::test {
namespace {

// A short rod run: enough for the chirp analysis, fast.
const std::string kShort = "--quiet --no-figures --set sim.duration_s=10";

void user_folder(const fs::path& d) {
  write_file(d / "y" / "summary.json", "{}");
  write_file(d / "y" / "thesis.tex", "keep");
}

// An earlier output of ours in d/prev (made by a real run).
void earlier_output(const fs::path& d) {
  const CliResult r = phdlab_in(d, "run rod_chirp " + kShort + " --out prev");
  ASSERT_EQ(r.status, 0) << r.output;
}

TEST(BadInputOutput, RefusedAndUntouched) {
  const std::vector<BadInput> cases = {
      {"users_folder", "run rod_chirp " + kShort + " --out y", 2, {"--out y", "not a PHD Lab output"}, user_folder},
      {"users_file_in_output", "run rod_chirp " + kShort + " --out prev", 2, {"notes.txt", "did not write"},
       [](const fs::path& d) {
         earlier_output(d);
         write_file(d / "prev" / "notes.txt", "mine");
       }},
      {"edited_output", "run rod_chirp " + kShort + " --out prev", 2, {"summary.json was changed"},
       [](const fs::path& d) {
         earlier_output(d);
         write_file(d / "prev" / "summary.json", "{\"edited\": true}");
       }},
      {"out_is_file", "run rod_chirp " + kShort + " --out f", 2, {"--out f", "not a folder"},
       [](const fs::path& d) { write_file(d / "f", "x"); }},
      {"out_dot", "run rod_chirp " + kShort + " --out .", 2, {"current folder"}, earlier_output},
      {"out_parent_of_cwd", "run rod_chirp " + kShort + " --out prev/..", 2, {"current folder"}, earlier_output},
      {"users_empty_folder_in_output", "run rod_chirp " + kShort + " --out prev/.", 2, {"sub", "did not write"},
       [](const fs::path& d) {
         earlier_output(d);
         fs::create_directories(d / "prev" / "sub");
       }},
      {"out_empty", "run rod_chirp " + kShort + " --out ''", 2, {"--out", "empty"}},
      {"seed_negative", "run rod_chirp " + kShort + " --seed -1 --out o", 2, {"--seed", "got '-1'"}},
      {"seed_too_large", "run rod_chirp " + kShort + " --seed 18446744073709551615 --out o", 2, {"--seed", "2^63"}},
      // Bad input creates nothing: neither ./runs nor a missing parent chain.
      {"bad_key_no_runs_folder", "run rod_chirp --quiet --set controller.phd.beta=7", 2, {"controller.phd.beta"}},
      {"bad_key_no_parents", "run rod_chirp --quiet --set controller.phd.beta=7 --out a/b/c", 2, {"controller.phd.beta"}},
      {"bad_urdf_no_parents", "run rod_chirp --quiet --set robot.urdf=none.urdf --out a/b/c", 2, {"robot.urdf"}},
      {"snapshot_over_fifo", "snapshot rod_chirp --time 1 --out fifo", 2, {"--out fifo", "a FIFO"},
       [](const fs::path& d) { ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0600), 0); }},
      {"snapshot_over_folder", "snapshot rod_chirp --time 1 --out shots", 2, {"--out shots", "a folder"},
       [](const fs::path& d) { fs::create_directory(d / "shots"); }},
      {"snapshot_over_link", "snapshot rod_chirp --time 1 --out l.png", 2, {"symbolic link"},
       [](const fs::path& d) {
         write_file(d / "real.png", "x");
         fs::create_symlink("real.png", d / "l.png");
       }},
      {"snapshot_over_dev_null", "snapshot rod_chirp --time 1 --out /dev/null", 2, {"/dev/null", "a device"}},
      {"list_without_data", "list", 2, {"no such folder", "PHDLAB_DATA_DIR"}, nullptr, "PHDLAB_DATA_DIR=/nonexistent"},
  };
  for (const BadInput& c : cases) expect_refused(c);
  struct stat st{};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

// Run from inside an earlier output, "--out ." and "--out ../prev/." name the current folder.
TEST(BadInputOutput, InsideAnEarlierOutput) {
  const fs::path d = scratch_dir("inside");
  earlier_output(d);
  const auto before = tree(d);
  for (const char* out : {".", "../prev/.", "../prev", ".."}) {
    const CliResult r = phdlab_in(d / "prev", "run rod_chirp " + kShort + " --out " + out);
    EXPECT_EQ(r.status, 2) << out << ": " << r.output;
    EXPECT_NE(r.output.find("current folder"), std::string::npos) << r.output;
  }
  EXPECT_EQ(tree(d), before);
}

TEST(BadInputOutput, AnEarlierOutputIsReplacedWhole) {
  const fs::path d = scratch_dir("replace");
  earlier_output(d);
  write_file(d / "prev" / "pd_m0.66kg" / "extra.csv", "");  // the user's, inside a case folder: refused
  EXPECT_EQ(phdlab_in(d, "run rod_chirp " + kShort + " --out prev").status, 2);
  fs::remove(d / "prev" / "pd_m0.66kg" / "extra.csv");
  const CliResult r = phdlab_in(d, "run rod_chirp " + kShort + " --set robot.tip_masses_kg=[1.5] --out prev");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "prev" / "phd_m1.50kg" / "timeseries.csv"));
  EXPECT_FALSE(fs::exists(d / "prev" / "phd_m0.66kg")) << "the earlier run's cases are gone";
  EXPECT_EQ(tree(d).count(".prev.lock"), 0u);
}

TEST(BadInputOutput, DefaultFoldersAreNeverReplaced) {
  const fs::path d = scratch_dir("default");
  for (int i = 0; i < 2; ++i) ASSERT_EQ(phdlab_in(d, "run rod_chirp " + kShort).status, 0);
  int n = 0;
  for (const auto& e : fs::directory_iterator(d / "runs")) n += e.path().filename().string().rfind("rod_chirp-", 0) == 0;
  EXPECT_EQ(n, 2) << describe_tree(tree(d));
}

TEST(BadInputOutput, TwoRunsToOneFolderTheSecondRefusesAtOnce) {
  const fs::path d = scratch_dir("concurrent");
  std::thread first([&] { EXPECT_EQ(phdlab_in(d, "run rod_chirp --quiet --no-figures --out r").status, 0); });
  // Wait until the first run holds the lock (its partial folder exists), then start the second.
  for (int i = 0; i < 2000; ++i) {
    bool partial = false;
    for (const auto& e : fs::directory_iterator(d)) partial = partial || e.path().filename().string().rfind("r.partial-", 0) == 0;
    if (partial) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto t0 = std::chrono::steady_clock::now();
  const CliResult second = phdlab_in(d, "run rod_chirp --quiet --no-figures --out r");
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  first.join();
  if (fs::exists(d / "r") && second.status == 0) GTEST_SKIP() << "the first run finished before the second started";
  EXPECT_EQ(second.status, 2) << second.output;
  EXPECT_NE(second.output.find("another phdlab run (PID "), std::string::npos) << second.output;
  EXPECT_LT(waited_s, 0.5 * 60) << "refused at once, not after simulating";
  EXPECT_TRUE(fs::exists(d / "r" / "summary.json"));
}

// Killed with SIGKILL (nothing can clean up): the next run to the same folder removes the partial folder.
TEST(BadInputOutput, KilledRunsLeaveNothingTheNextRunKeeps) {
  const fs::path d = scratch_dir("killed");
  const std::string cmd = "cd '" + d.string() + "' && " + PHDLAB_BIN +
                          " run rod_chirp --quiet --out r > /dev/null 2>&1 & pid=$!; for i in $(seq 2000); do"
                          " ls -d '" + d.string() + "'/r.partial-* > /dev/null 2>&1 && break; sleep 0.005; done;"
                          " kill -KILL $pid; wait $pid 2> /dev/null; true";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ASSERT_EQ(phdlab_in(d, "run rod_chirp " + kShort + " --out r").status, 0);
  const auto t = tree(d);
  for (const auto& [name, kind] : t) {
    EXPECT_TRUE(name == "r" || name.rfind("r/", 0) == 0) << "left behind: " << name;
  }
}

// Ctrl-C and SIGTERM: 128 + the signal, "interrupted", nothing written.
TEST(BadInputOutput, SignalsExitWith128PlusTheSignal) {
  for (const auto& [sig, status] : std::vector<std::pair<std::string, int>>{{"INT", 130}, {"TERM", 143}, {"HUP", 129}}) {
    const fs::path d = scratch_dir("signal_" + sig);
    const std::string cmd = "cd '" + d.string() + "' && { " + PHDLAB_BIN +
                            " run rod_chirp --quiet --out r > log 2>&1 & pid=$!; for i in $(seq 2000); do"
                            " ls -d r.partial-* > /dev/null 2>&1 && break; sleep 0.005; done;"
                            " kill -" + sig + " $pid; wait $pid; echo $? > status; }";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const int got = std::stoi(read_file(d / "status"));
    if (got == 0) GTEST_SKIP() << "the run finished before the signal";
    EXPECT_EQ(got, status) << sig;
    EXPECT_NE(read_file(d / "log").find("interrupted by SIG" + sig), std::string::npos) << read_file(d / "log");
    const auto t = tree(d);
    EXPECT_EQ(t.size(), 2u) << describe_tree(t);  // log and status only
  }
}

}  // namespace
}  // namespace phd::test

namespace phd::test {
namespace {

// Every case diverges; the one reported is the first in case order, whatever --jobs.
TEST(BadInputOutput, TheReportedDivergenceDoesNotDependOnJobs) {
  const fs::path d = scratch_dir("diverge_jobs");
  std::string first;
  for (const char* jobs : {"1", "2", "4"}) {
    const CliResult r = phdlab_in(d, std::string("run rod_chirp ") + kShort +
                                         " --set controller.phd.k=1e8 --set controller.pd.k=1e8 --out o --jobs " + jobs);
    EXPECT_EQ(r.status, 3) << r.output;
    EXPECT_NE(r.output.find("case 'phd_m0.66kg'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("dt"), std::string::npos) << "says what usually causes it: " << r.output;
    if (first.empty()) first = r.output;
    EXPECT_EQ(r.output, first) << "--jobs " << jobs;
  }
  EXPECT_TRUE(tree(d).empty()) << describe_tree(tree(d));
}

}  // namespace
}  // namespace phd::test
