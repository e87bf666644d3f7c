// SPDX-License-Identifier: BSD-3-Clause
// OutputDir: a run only ever replaces what PHD Lab wrote, creates nothing before open(), locks its
// target and cleans up after runs that died.
#include "experiments/output.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "physics/errors.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("phd_output_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string get(const fs::path& p) {
  std::ifstream f(p);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// A complete run into target writing summary.json = text and a case file.
void run_into(const fs::path& target, const std::string& text) {
  OutputDir out(target.string());
  out.write_text("summary.json", text);
  out.write_text("case/timeseries.csv", "t\n0\n");
  out.commit();
}

// Expects constructing (and opening) an OutputDir at target to throw InputError holding `words`.
void expect_refused(const fs::path& target, const std::string& words) {
  try {
    OutputDir out(target.string());
    out.open();
    ADD_FAILURE() << target << " was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

// Runs in a child a fresh PID that is gone once this returns.
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int st = 0;
  ::waitpid(pid, &st, 0);
  return pid;
}

TEST(OutputDir, NewTargetGetsTheResultsAndAMarkerListingThem) {
  const fs::path d = fresh("new");
  run_into(d / "r", "{}\n");
  EXPECT_EQ(get(d / "r" / "summary.json"), "{}\n");
  const auto marker = nlohmann::json::parse(get(d / "r" / OutputDir::kMarkerFile));
  EXPECT_EQ(marker["files"]["summary.json"], 3);
  EXPECT_EQ(marker["files"]["case/timeseries.csv"], 4);
  EXPECT_EQ(marker["files"].size(), 2u);
  // Nothing else is left beside it: no partial folder, no lock.
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename(), "r");
}

TEST(OutputDir, ReplacesAnEarlierOutputOfItsOwn) {
  const fs::path d = fresh("replace");
  run_into(d / "r", "old");
  {
    OutputDir out((d / "r").string());
    out.write_text("summary.json", "new");
    out.commit();
    EXPECT_FALSE(fs::exists(d / ".r.lock")) << "commit releases the lock";
  }
  EXPECT_EQ(get(d / "r" / "summary.json"), "new");
  EXPECT_FALSE(fs::exists(d / "r" / "case")) << "the earlier run's files are gone";
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename(), "r");
}

TEST(OutputDir, RefusesAFolderHoldingAUsersFiles) {
  const fs::path d = fresh("users");
  // Looks like an output (summary.json) but has no marker: today's data-loss case.
  put(d / "y" / "summary.json", "{}");
  put(d / "y" / "thesis.tex", "keep");
  expect_refused(d / "y", "not a PHD Lab output");
  // An earlier output of ours, to which the user added a file or changed one.
  run_into(d / "r", "{}");
  fs::create_directory(d / "r" / "sub");
  expect_refused(d / "r", "sub (an empty folder), which PHD Lab did not write");
  fs::remove(d / "r" / "sub");
  put(d / "r" / "notes.txt", "mine");
  expect_refused(d / "r", "notes.txt, which PHD Lab did not write");
  fs::remove(d / "r" / "notes.txt");
  put(d / "r" / "case" / "timeseries.csv", "edited by hand\n");
  expect_refused(d / "r", "case/timeseries.csv was changed");
  put(d / "file", "x");
  expect_refused(d / "file", "not a folder");
  fs::create_directory_symlink(d / "r", d / "link");
  expect_refused(d / "link", "symbolic link");
  EXPECT_EQ(get(d / "y" / "thesis.tex"), "keep");
  EXPECT_EQ(get(d / "r" / "case" / "timeseries.csv"), "edited by hand\n");
  EXPECT_TRUE(fs::exists(d / "r" / "summary.json"));
}

TEST(OutputDir, AcceptsAnEmptyFolder) {
  const fs::path d = fresh("empty");
  fs::create_directory(d / "e");
  run_into(d / "e", "{}");
  EXPECT_EQ(get(d / "e" / "summary.json"), "{}");
}

TEST(OutputDir, NeverTheCurrentFolderOrAnAncestor) {
  const fs::path d = fresh("cwd");
  run_into(d / "prev", "{}");
  const fs::path here = fs::current_path();
  fs::current_path(d / "prev");
  expect_refused(".", "current folder");
  expect_refused("..", "current folder");
  expect_refused((d / "prev" / ".").string(), "current folder");
  expect_refused("/", "current folder");
  fs::current_path(here);
  EXPECT_TRUE(fs::exists(d / "prev" / "summary.json"));
  // Outside it, "prev/." is prev itself: an output of ours, replaced.
  OutputDir out((d / "prev" / ".").string());
  EXPECT_EQ(out.final_path(), (d / "prev").string());
}

TEST(OutputDir, CreatesNothingBeforeOpen) {
  const fs::path d = fresh("lazy");
  {
    OutputDir out((d / "a" / "b" / "c").string());
    EXPECT_FALSE(fs::exists(d / "a"));
  }
  EXPECT_FALSE(fs::exists(d / "a"));
  {
    OutputDir out((d / "a" / "b" / "c").string());
    out.open();
    EXPECT_TRUE(fs::is_directory(out.temp_path()));
  }
  EXPECT_FALSE(fs::exists(d / "a" / "b" / "c")) << "never committed";
  for (const auto& e : fs::directory_iterator(d / "a" / "b")) ADD_FAILURE() << "left behind: " << e.path();
}

TEST(OutputDir, ASecondRunToTheSameTargetRefusesAtOnceNamingTheHolder) {
  const fs::path d = fresh("lock");
  OutputDir first((d / "r").string());
  first.open();
  try {
    OutputDir second((d / "r").string());
    second.open();
    ADD_FAILURE() << "two runs hold one target";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("PID " + std::to_string(::getpid())), std::string::npos) << e.what();
  }
  first.write_text("summary.json", "{}");
  first.commit();
  EXPECT_TRUE(fs::exists(d / "r" / "summary.json"));
}

TEST(OutputDir, RemovesPartialFoldersOfRunsThatDied) {
  const fs::path d = fresh("stale");
  const pid_t gone = dead_pid();
  put(d / ("r.partial-" + std::to_string(gone)) / "summary.json", "half");
  put(d / ("r.partial-" + std::to_string(::getppid())) / "x", "a live run's");  // alive: kept
  put(d / ("other.partial-" + std::to_string(gone)) / "x", "another target's");  // not ours: kept
  run_into(d / "r", "{}");
  EXPECT_FALSE(fs::exists(d / ("r.partial-" + std::to_string(gone))));
  EXPECT_TRUE(fs::exists(d / ("r.partial-" + std::to_string(::getppid()))));
  EXPECT_TRUE(fs::exists(d / ("other.partial-" + std::to_string(gone))));
}

TEST(OutputDir, LongNamesFitTheFileSystem) {
  const fs::path d = fresh("long");
  const std::string name(250, 'a');  // legal; "<name>.partial-<pid>" would not be
  run_into(d / name, "{}");
  EXPECT_EQ(get(d / name / "summary.json"), "{}");
  run_into(d / name, "{}");  // and again, replacing it
  std::string left;
  for (const auto& e : fs::directory_iterator(d)) left += e.path().filename().string() == name ? "" : e.path().string();
  EXPECT_EQ(left, "");
}

TEST(OutputDir, DefaultFolderIsNeverReplaced) {
  const fs::path d = fresh("fresh");
  run_into(d / "rod-1200", "first");
  OutputDir out((d / "rod-1200").string(), OutputDir::Existing::kPickFreshName);
  out.write_text("summary.json", "second");
  out.commit();
  EXPECT_EQ(out.final_path(), (d / "rod-1200-2").string());
  EXPECT_EQ(get(d / "rod-1200" / "summary.json"), "first");
  EXPECT_EQ(get(d / "rod-1200-2" / "summary.json"), "second");
}

TEST(OutputDir, WriteErrorsNameTheTarget) {
  const fs::path d = fresh("names");
  OutputDir out((d / "r").string());
  fs::create_directories(fs::path(out.path("x")).parent_path());
  fs::create_directory(out.path("blocked"));  // a folder where a file is to be written
  try {
    out.write_text("blocked", "x");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((d / "r" / "blocked").string()), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find(".partial"), std::string::npos) << e.what();
  }
}

// Off a terminal (as under CTest) the progress line is one line each 5 s at most, however often the
// cases report; shares of a phase add up, so cases on two threads do not make it jump back and forth.
TEST(Progress, OffATerminalLinesAreThrottledAndSharesAddUp) {
  ::testing::internal::CaptureStderr();  // stderr is then a file, not a terminal
  {
    Progress p("exp", true, std::chrono::steady_clock::duration::zero());
    for (int i = 0; i < 200; ++i) p.update(i / 200.0, "case a");
  }
  const std::string one = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 1) << one;
  EXPECT_NE(one.find("exp:   0% case a"), std::string::npos) << one;

  ::testing::internal::CaptureStderr();
  {
    Progress p("exp", true, std::chrono::milliseconds(50));
    p.update_share("cases", 0.0, 0.5, 0.8, "case a");  // before the first line: kept, not shown
    p.update_share("refs", 0.0, 1.0, 0.9, "case a");   // another phase: its own shares
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    p.update_share("cases", 0.5, 1.0, 0.5, "case b");  // a 80 % of its half, b 50 % of its: 65 %
  }
  const std::string shares = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(std::count(shares.begin(), shares.end(), '\n'), 1) << shares;
  EXPECT_NE(shares.find("exp:  65% cases, case b"), std::string::npos) << shares;
}

}  // namespace
}  // namespace phd::exp
