// SPDX-License-Identifier: BSD-3-Clause
// Running the real phdlab executable in a scratch folder, for the table-driven bad-input suites.
//
//   const BadInput cases[] = {
//     {"seed_negative", "run rod_chirp --seed -1 --out o", 2, {"--seed", ">= 0"}},
//     {"urdf_fifo", "run rod_chirp --set robot.urdf=f.urdf --out o", 2, {"f.urdf", "regular file"},
//      [](const fs::path& d) { mkfifo((d / "f.urdf").c_str(), 0600); }},
//   };
//   for (const BadInput& c : cases) expect_refused(c);
//
// Every case runs in a fresh folder of its own (the working directory of phdlab), so "nothing
// created" means: the folder holds exactly what the case's setup put there, before and after.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace phd::test {

namespace fs = std::filesystem;

struct CliResult {
  int status = -1;     // exit status; 128 + signal when killed by a signal
  std::string output;  // stdout and stderr
};

// Runs `phdlab ARGS` with the working directory `cwd` (empty: this process's). ARGS is shell text;
// env (shell text too, e.g. "PHDLAB_DATA_DIR=/nowhere") is set for phdlab only.
inline CliResult phdlab_in(const fs::path& cwd, const std::string& args, const std::string& env = "") {
  std::string cmd;
  if (!cwd.empty()) cmd = "cd '" + cwd.string() + "' && ";
  cmd += env + (env.empty() ? "" : " ") + "exec " + std::string(PHDLAB_BIN) + " " + args + " 2>&1 </dev/null";
  CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : (WIFSIGNALED(raw) ? 128 + WTERMSIG(raw) : -1);
  return r;
}

// A fresh empty folder under the test temp dir (removed first if a previous run left it).
inline fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("phdlab_cli_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline std::string write_file(const fs::path& p, const std::string& content) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << content;
  return p.string();
}

inline std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// A shipped file of the source tree, e.g. shipped("experiments/rod_chirp.toml").
inline std::string shipped(const std::string& rel) { return std::string(PHDLAB_SOURCE_DATA_DIR) + "/" + rel; }

// Every entry below dir (relative path -> "d" for folders, else type and size), links not followed.
inline std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::none, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::file_status s = it->symlink_status(ec);
    std::string what = fs::is_directory(s) ? "d" : fs::is_regular_file(s) ? "f" : "o";
    if (fs::is_regular_file(s)) what += std::to_string(it->file_size(ec));
    out[fs::relative(it->path(), dir).string()] = what;
  }
  return out;
}

inline std::string describe_tree(const std::map<std::string, std::string>& t) {
  std::string s;
  for (const auto& [k, v] : t) s += "  " + k + " (" + v + ")\n";
  return s.empty() ? "  (empty)\n" : s;
}

// One bad input: phdlab ARGS run in a fresh folder after setup(folder) must exit with `status`, print
// exactly one line holding every fragment, and leave the folder as setup made it.
struct BadInput {
  std::string name{};                            // names the case in failure messages and its folder
  std::string args{};                            // shell text; relative paths are inside the folder
  int status = 2;
  std::vector<std::string> fragments{};          // each must appear in the message
  std::function<void(const fs::path&)> setup{};  // may be empty
  std::string env{};                             // e.g. "PHDLAB_DATA_DIR=/nowhere"; may be empty
};

inline void expect_refused(const BadInput& c) {
  SCOPED_TRACE("case " + c.name + ": phdlab " + c.args);
  const fs::path dir = scratch_dir(c.name);
  if (c.setup) c.setup(dir);
  const auto before = tree(dir);
  const CliResult r = phdlab_in(dir, c.args, c.env);
  EXPECT_EQ(r.status, c.status) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << "not one line:\n" << r.output;
  for (const auto& f : c.fragments) {
    EXPECT_NE(r.output.find(f), std::string::npos) << "'" << f << "' not in: " << r.output;
  }
  const auto after = tree(dir);
  EXPECT_EQ(before, after) << "the folder changed.\nbefore:\n" << describe_tree(before) << "after:\n" << describe_tree(after);
}

}  // namespace phd::test
