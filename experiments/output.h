// SPDX-License-Identifier: BSD-3-Clause
// Writing results safely: a run writes into a temporary sibling directory that is renamed into place
// only when the run completes; a failed or interrupted run leaves nothing at the output path.
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace phd::exp {

// One CSV field: as is, or double-quoted (quotes doubled) when it holds a comma, quote or newline (a
// column named after a URDF joint may).
std::string csv_field(const std::string& text);

// Column-major table written as CSV with shortest round-trip number formatting (std::to_chars).
struct CsvTable {
  std::vector<std::string> names;              // [columns] header, units in the names
  std::vector<const std::vector<double>*> columns;  // [columns] each [rows], not owned
  void add(const std::string& name, const std::vector<double>& column);
  std::string to_string(int decimate = 1) const;  // every decimate-th row
  // Streams the table to a file (no whole-file string in memory). Throws InputError if it cannot write.
  void write(const std::string& path, int decimate = 1) const;
};

// Where a run's results go, and the rules that keep a user's files safe:
// - the run writes into "<out>.partial-<pid>" beside the target, renamed into place when complete;
// - an existing target is replaced only when it is an earlier PHD Lab output: it carries the marker
//   file (kMarkerFile, listing every file PHD Lab wrote there with its size) and holds nothing else,
//   or it is an empty folder. Anything else (a user's folder, a file, a link, the current folder or
//   one of its ancestors) is refused with InputError and left untouched;
// - open() takes an exclusive lock (flock on "<parent>/.<name>.lock") held until the object dies: a
//   second run to the same target refuses at once, naming the holder's PID;
// - open() removes the partial folders that runs which died (their PID is gone) left for this target.
class OutputDir {
 public:
  static constexpr const char* kMarkerFile = "phdlab_output.json";
  enum class Existing {
    kReplaceOwn,     // --out DIR: replace an earlier PHD Lab output there, refuse anything else
    kPickFreshName,  // default runs/<name>-<time>: never replace; take "<name>-2", "-3", ... instead
  };

  // Checks the target; creates nothing. Throws InputError when the target can never be written.
  explicit OutputDir(std::string final_path, Existing existing = Existing::kReplaceOwn);
  ~OutputDir();  // removes the temporary folder unless committed; releases the lock
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  // Creates the parent folders, takes the lock, removes stale partial folders and creates the
  // temporary folder. Call it once the input is validated; path() calls it when it has not been.
  void open() const;
  bool is_open() const { return lock_fd_ >= 0; }

  // Path inside the temporary directory; creates the parent folders.
  std::string path(const std::string& relative) const;
  void write_text(const std::string& relative, std::string_view content) const;
  void write_csv(const std::string& relative, const CsvTable& table, int decimate = 1) const;
  // Writes the marker, checks the target again, then moves the temporary folder onto it (an earlier
  // output is exchanged atomically and then removed) and releases the lock.
  void commit();
  // The target (known once open() ran for kPickFreshName) and the temporary folder.
  const std::string& final_path() const { return final_; }
  const std::string& temp_path() const { return temp_; }

 private:
  void lock_and_prepare(const std::string& target) const;
  bool try_lock(const std::string& target) const;
  void remove_stale_partials() const;
  void release_lock() const;

  mutable std::string final_, temp_, lock_path_;
  Existing existing_;
  mutable int lock_fd_ = -1;
  bool committed_ = false;
};

// Throws InputError unless `target` may receive a run's results: absent, an empty folder, or an
// earlier PHD Lab output holding only what PHD Lab wrote there; never the current folder or an
// ancestor of it. `what` names the option ("--out").
void check_replaceable_output(const std::string& target, const std::string& what);

// The signal (SIGINT, SIGTERM, SIGHUP) that asked the run to stop, or 0. Set by the handler that the
// application installs; long loops poll it through throw_if_interrupted().
std::atomic<int>& interrupt_signal();
// Throws phd::Interrupted when a signal asked the run to stop.
void throw_if_interrupted();

// A progress line on stderr, shown only once the task has run for more than a second, then at most every
// 0.2 s on a terminal (rewritten in place) and every 5 s elsewhere (one line each: logs of CI and batch
// jobs). Thread-safe.
class Progress {
 public:
  // `first_after`: how long the task runs before its first line (tests shorten it).
  Progress(std::string label, bool enabled,
           std::chrono::steady_clock::duration first_after = std::chrono::seconds(1));
  ~Progress();
  // The task is `fraction` (0..1) done.
  void update(double fraction, std::string_view what);
  // A share [lo, hi) of the phase `phase` (e.g. one case of n on its own thread) is `fraction` done: the
  // line shows the phase's whole progress, the sum of its shares, so cases running side by side do not
  // make it jump back and forth. A phase met again goes on from where it was.
  void update_share(std::string_view phase, double lo, double hi, double fraction, std::string_view what);

 private:
  void show(double fraction, std::string_view what);  // under mutex_

  std::string label_;
  bool enabled_;
  bool printed_ = false;    // a line was printed (the throttle runs from it)
  bool open_line_ = false;  // a terminal line without its newline yet
  std::chrono::steady_clock::duration first_after_;
  std::chrono::steady_clock::time_point start_, last_;
  std::map<std::string, std::map<double, double>, std::less<>> shares_;  // phase -> lo -> done part of the whole
  std::mutex mutex_;  // cases may report from several threads
};

}  // namespace phd::exp
