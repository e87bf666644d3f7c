// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/sweep_run.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>

#include "experiments/experiment.h"
#include "experiments/build_info.h"
#include "experiments/media.h"
#include "experiments/parallel.h"
#include "experiments/sweep_collect.h"
#include "experiments/sweep_figure.h"
#include "physics/errors.h"
#include "physics/input_file.h"
#include "physics/output_file.h"
#include "render/dynamic_library.h"

namespace fs = std::filesystem;

namespace phd::exp {
namespace {

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string read_text(const fs::path& p) {
  try {
    return physics::read_regular_file(p.string(), physics::kMaxExperimentFileBytes, "file");
  } catch (const InputError&) {
    return "";
  }
}

// The lock on DIR: exclusive for a run of the whole sweep, shared for shard and index runs.
class SweepLock {
 public:
  SweepLock(const fs::path& dir, bool exclusive) {
    const fs::path path = dir / ".sweep.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(path.string() + ": cannot create the sweep's lock file (" + std::strerror(errno) + ")");
    if (::flock(fd_, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0) {
      std::string holder = read_text(path);
      while (!holder.empty() && holder.back() == '\n') holder.pop_back();
      ::close(fd_);
      fd_ = -1;
      if (exclusive) {
        throw InputError(dir.string() + ": another phdlab sweep run is using this folder (" +
                         (holder.empty() ? std::string("sharded runs") : holder) +
                         "); wait for it to finish or use another --out");
      }
      throw InputError(dir.string() + ": a phdlab sweep run of the whole sweep is using this folder (" + holder +
                       "); wait for it to finish or use another --out");
    }
    exclusive_ = exclusive;
    if (exclusive) {
      const std::string who = "pid " + std::to_string(::getpid()) + " on " + host_name() + "\n";
      if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, who.data(), who.size(), 0) != static_cast<ssize_t>(who.size())) {
        // The holder's name is a courtesy for the message of a second run; the lock itself holds.
      }
    }
  }
  // The file stays (removing a lock file another process may be opening would let two hold it); the
  // holder's name goes, so that it does not read as a run that is still going.
  ~SweepLock() {
    if (fd_ >= 0 && exclusive_ && ::ftruncate(fd_, 0) != 0) {
      // Only the courtesy text stays behind.
    }
    if (fd_ >= 0) ::close(fd_);
  }
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

 private:
  int fd_ = -1;
  bool exclusive_ = false;
};

// Staging names: "<folder>@<host>@<pid>" and whatever OutputDir derives from them.
bool stale_staging(const std::string& name, bool all, const std::string& host) {
  if (all) return true;
  const std::string n = name.starts_with(".") ? name.substr(1) : name;
  const auto a = n.find('@');
  const auto b = a == std::string::npos ? std::string::npos : n.find('@', a + 1);
  if (b == std::string::npos) return false;
  if (n.substr(a + 1, b - a - 1) != host) return false;  // another host's: its owner cleans it
  int pid = 0;
  const char* begin = n.data() + b + 1;
  std::from_chars(begin, n.data() + n.size(), pid);
  return pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH;
}

void remove_stale_staging(const fs::path& partial, bool all) {
  std::error_code ec;
  if (!fs::is_directory(partial, ec)) return;
  const std::string host = host_name();
  for (const auto& e : fs::directory_iterator(partial, ec)) {
    if (stale_staging(e.path().filename().string(), all, host)) fs::remove_all(e.path(), ec);
  }
}

// Progress and failures on stderr, from any worker thread.
class SweepReporter {
 public:
  SweepReporter(std::string name, std::size_t todo, bool progress)
      : name_(std::move(name)), todo_(todo), progress_(progress), tty_(::isatty(2) != 0),
        start_(std::chrono::steady_clock::now()) {}
  ~SweepReporter() {
    if (shown_) std::fprintf(stderr, "\n");
  }
  void started() {
    std::lock_guard<std::mutex> lock(mutex_);
    ++running_;
    show(false);
  }
  void finished(bool ok, const std::string& failure) {
    std::lock_guard<std::mutex> lock(mutex_);
    --running_;
    ++done_;
    if (!ok) {
      ++failed_;
      if (shown_) std::fprintf(stderr, "\r\033[K");
      std::fprintf(stderr, "phdlab: %s\n", failure.c_str());
      shown_ = false;
    }
    show(done_ == todo_);
  }

 private:
  void show(bool last) {
    if (!progress_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!last && now - last_ < std::chrono::milliseconds(tty_ ? 200 : 10000)) return;
    last_ = now;
    const double elapsed_s = std::chrono::duration<double>(now - start_).count();
    std::string eta = "?";
    if (done_ > 0) {
      const double left_s = elapsed_s / static_cast<double>(done_) * static_cast<double>(todo_ - done_);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.0f s", left_s);
      eta = buf;
    }
    const std::string bar = media_progress_bar(todo_ ? static_cast<double>(done_) / static_cast<double>(todo_) : 1.0);
    std::fprintf(stderr, "%ssweep %s %s %zu/%zu done, %zu failed, %zu running, ETA %s%s", tty_ ? "\r\033[K" : "",
                 name_.c_str(), bar.c_str(), done_, todo_, failed_, running_, eta.c_str(), tty_ ? "" : "\n");
    std::fflush(stderr);
    shown_ = tty_;
  }

  std::string name_;
  std::size_t todo_, done_ = 0, failed_ = 0, running_ = 0;
  bool progress_, tty_, shown_ = false;
  std::chrono::steady_clock::time_point start_, last_{};
  std::mutex mutex_;
};

std::string point_label(const SweepSpec& s, const SweepPoint& p) {
  std::string label;
  for (size_t k = 0; k < s.axes.size(); ++k) label += (k ? ", " : "") + s.axes[k].key + " = " + p.values[k];
  return label;
}

// Moves a complete staging folder onto DIR/runs/<folder> (an earlier one, failed or forced, is put aside
// first and removed after).
void publish(const fs::path& stage, const fs::path& final_dir, const fs::path& partial) {
  std::error_code ec;
  fs::path old;
  if (fs::exists(final_dir, ec)) {
    old = partial / (stage.filename().string() + "@old");
    fs::rename(final_dir, old, ec);
    if (ec) throw InputError(final_dir.string() + ": cannot move the earlier result aside (" + ec.message() + ")");
  }
  fs::rename(stage, final_dir, ec);
  if (ec) throw InputError(final_dir.string() + ": cannot write the point's folder (" + ec.message() + ")");
  if (!old.empty()) fs::remove_all(old, ec);
}

struct PointRun {
  bool ok = true;
  int exit_status = 0;
  std::string message;
};

// Runs one point into its staging folder and publishes it with its status.json.
PointRun run_point(const SweepSpec& spec, const SweepPoint& p, const fs::path& dir, int case_jobs) {
  const fs::path partial = dir / "runs" / ".partial";
  const fs::path stage = partial / (p.folder() + "@" + host_name() + "@" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(stage, ec);
  fs::create_directories(partial, ec);
  const auto t0 = std::chrono::steady_clock::now();
  PointRun r;
  RunOptions opt;
  opt.overrides = p.overrides;
  opt.overrides_dir = sweep_overrides_dir(spec);
  opt.out_dir = stage.string();
  opt.progress = false;
  opt.figures = false;
  opt.jobs = case_jobs;
  try {
    run_experiment(spec.base, opt);
  } catch (const Interrupted&) {
    fs::remove_all(stage, ec);
    throw;
  } catch (const InputError& e) {
    r = {false, 2, e.what()};
  } catch (const SimulationError& e) {
    r = {false, 3, std::string("simulation failed: ") + e.what()};
  } catch (const render::MissingLibraryError& e) {
    r = {false, 4, e.what()};  // OSMesa or FFmpeg is not installed: not a bug (phdlab's exit status 4)
  } catch (const std::exception& e) {
    r = {false, 1, std::string("internal error: ") + e.what()};
  }
  throw_if_interrupted();
  fs::remove(partial / ("." + stage.filename().string() + ".lock"), ec);  // OutputDir's lock file
  if (!r.ok) {
    fs::remove_all(stage, ec);
    fs::create_directories(stage, ec);
    write_file_atomically((stage / "experiment.toml").string(), p.resolved_toml, "sweep point");
  }
  nlohmann::json status = nlohmann::json::object();
  status["index"] = p.index;
  status["run_id"] = p.run_id;
  status["status"] = r.ok ? "ok" : "failed";
  status["exit_status"] = r.exit_status;
  status["message"] = r.message;
  status["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  status["host"] = host_name();
  status["pid"] = ::getpid();
  status["program_version"] = program_version();
  status["program_commit"] = program_commit();  // as summary.json's "program" (build_info.h)
  if (const char* job = std::getenv("SLURM_JOB_ID")) status["slurm_job_id"] = job;
  write_file_atomically((stage / "status.json").string(), status.dump(2) + "\n", "sweep point");
  publish(stage, dir / "runs" / p.folder(), partial);
  return r;
}

}  // namespace

std::string sweep_out_dir(const SweepSpec& spec, const SweepOptions& options) {
  return options.out_dir.empty() ? "sweeps/" + spec.name : options.out_dir;
}

std::string point_status(const std::string& dir, const SweepPoint& point) {
  const fs::path p = fs::path(dir) / "runs" / point.folder() / "status.json";
  const std::string text = read_text(p);
  if (text.empty()) return "";
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.contains("status") || !j["status"].is_string()) return "";
  return j["status"].get<std::string>();
}

namespace {

// The refusals of a folder whose manifest is not this sweep's. The same axes and values under other run
// ids mean the experiments resolved differently when it was planned: another phdlab version (a key added
// or changed) or an edited base experiment, whose results a resume would mix with these.
std::string other_ids_refusal(const std::string& dir) {
  return "--out " + dir + ": holds this sweep's points under other run ids: their experiments resolved differently when it " +
         "was planned (an edited [set] or base experiment, a moved URDF, another phdlab version), and resuming would mix the " +
         "two; use another --out, or remove " + dir + " to start over";
}

std::string other_sweep_refusal(const SweepSpec& spec, const std::string& dir) {
  return "--out " + dir + ": holds the manifest of another sweep (or of an edited sweep file), not of " + spec.path +
         "; use another --out";
}

// Whether two manifests' rows differ in their run ids only.
bool only_ids_differ(const std::vector<std::vector<std::string>>& a, const std::vector<std::vector<std::string>>& b) {
  if (a.size() != b.size() || a.empty() || a[0] != b[0]) return false;
  for (std::size_t i = 1; i < a.size(); ++i) {
    if (a[i].size() != b[i].size() || a[i].size() < 2) return false;
    for (std::size_t c = 0; c < a[i].size(); ++c) {
      if (c != 1 && a[i][c] != b[i][c]) return false;
    }
  }
  return true;
}

}  // namespace

void check_sweep_dir(const SweepSpec& spec, const std::string& dir) {
  std::error_code ec;
  const fs::path d(dir);
  if (!fs::exists(fs::symlink_status(d, ec))) return;
  if (!fs::is_directory(d, ec)) throw InputError("--out " + dir + ": exists and is not a folder");
  const fs::path manifest = d / "manifest.csv";
  if (fs::exists(manifest, ec)) {
    const std::string text = read_text(manifest);
    const std::string planned = manifest_csv(spec);
    if (text != planned) {
      throw InputError(only_ids_differ(parse_csv(text), parse_csv(planned)) ? other_ids_refusal(dir) : other_sweep_refusal(spec, dir));
    }
    return;
  }
  bool empty = true;  // a lock file alone: a run stopped before it wrote the manifest
  for (const auto& e : fs::directory_iterator(d, ec)) empty = empty && e.path().filename() == ".sweep.lock";
  if (!empty) {
    throw InputError("--out " + dir + ": exists and is not a sweep folder (no manifest.csv); expected a new or empty folder");
  }
}

bool adopt_manifest(SweepSpec& spec, const std::string& dir) {
  const fs::path manifest = fs::path(dir) / "manifest.csv";
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) return false;
  const auto rows = parse_csv(read_text(manifest));
  const std::string refused = other_sweep_refusal(spec, dir);
  std::vector<std::string> header = {"index", "run_id"};
  for (const auto& a : spec.axes) header.push_back(a.key);
  if (spec.repeats > 1) {
    header.emplace_back("repeat");
    header.emplace_back("seed");
  }
  if (rows.size() != spec.points.size() + 1 || rows[0] != header) throw InputError(refused);
  for (SweepPoint& p : spec.points) {
    const auto& row = rows[p.index + 1];
    std::vector<std::string> expected = {std::to_string(p.index), p.run_id.empty() ? row[1] : p.run_id};
    expected.insert(expected.end(), p.values.begin(), p.values.end());
    if (spec.repeats > 1) {
      expected.push_back(std::to_string(p.repeat));
      expected.push_back(std::to_string(p.seed));
    }
    const bool id_ok = row.size() > 1 && row[1].size() == 16 && row[1].find_first_not_of("0123456789abcdef") == std::string::npos;
    if (id_ok && row != expected && only_ids_differ({rows[0], row}, {rows[0], expected})) throw InputError(other_ids_refusal(dir));
    if (row != expected || !id_ok) throw InputError(refused);
    p.run_id = row[1];
  }
  return true;
}

std::vector<std::size_t> parse_index_list(const std::string& text, std::size_t count) {
  std::vector<std::size_t> out;
  const std::string expected = "--index '" + text + "': expected point indices in [0, " + std::to_string(count - 1) +
                               "] as K, A-B or a comma list";
  size_t at = 0;
  while (at <= text.size()) {
    const size_t comma = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, comma - at);
    const size_t dash = item.find('-');
    auto num = [&](const std::string& t) {
      std::size_t v = 0;
      const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
      if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || v >= count) throw InputError(expected);
      return v;
    };
    const std::size_t a = num(dash == std::string::npos ? item : item.substr(0, dash));
    const std::size_t b = dash == std::string::npos ? a : num(item.substr(dash + 1));
    if (b < a) throw InputError(expected);
    for (std::size_t i = a; i <= b; ++i) out.push_back(i);
    at = comma + 1;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::pair<int, int> parse_shard(const std::string& text) {
  const std::string expected = "--shard '" + text + "': expected I/N with 0 <= I < N (e.g. 0/4)";
  const size_t slash = text.find('/');
  if (slash == std::string::npos) throw InputError(expected);
  int i = -1, n = 0;
  const auto r1 = std::from_chars(text.data(), text.data() + slash, i);
  const auto r2 = std::from_chars(text.data() + slash + 1, text.data() + text.size(), n);
  if (r1.ec != std::errc() || r1.ptr != text.data() + slash || r2.ec != std::errc() ||
      r2.ptr != text.data() + text.size() || n < 1 || i < 0 || i >= n) {
    throw InputError(expected);
  }
  return {i, n};
}

SweepRunResult run_sweep(const SweepSpec& spec, const SweepOptions& options) {
  SweepRunResult result;
  result.out_dir = sweep_out_dir(spec, options);
  const fs::path dir(result.out_dir);
  check_sweep_dir(spec, result.out_dir);

  // The selection: every point, a shard, or the given indices.
  std::vector<std::size_t> selected;
  for (const auto& p : spec.points) {
    if (options.shard && static_cast<int>(p.index % options.shard->second) != options.shard->first) continue;
    if (!options.indices.empty() && !std::binary_search(options.indices.begin(), options.indices.end(), p.index)) continue;
    selected.push_back(p.index);
  }
  result.selected = selected.size();

  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("--out " + result.out_dir + ": cannot create the folder (" + ec.message() + ")");
  const bool whole = !options.shard && options.indices.empty();
  SweepLock lock(dir, whole);
  if (!fs::exists(dir / "manifest.csv", ec)) write_file_atomically((dir / "manifest.csv").string(), manifest_csv(spec), "--out");
  remove_stale_staging(dir / "runs" / ".partial", whole);

  std::vector<std::size_t> todo;
  for (std::size_t i : selected) {
    const std::string st = point_status(result.out_dir, spec.points[i]);
    if (st.empty() || options.force || (st == "failed" && options.rerun_failed)) {
      todo.push_back(i);
    } else {
      ++result.skipped;
    }
  }
  const int point_jobs = worker_count(options.jobs, todo.size());
  const int case_jobs = point_jobs <= 1 ? options.jobs : 1;  // a lone point runs its cases on the cores
  SweepReporter reporter(spec.name, todo.size(), options.progress);
  std::atomic<std::size_t> ran{0};
  parallel_for(todo, point_jobs, [&](std::size_t i) {
    throw_if_interrupted();
    const SweepPoint& p = spec.points[i];
    reporter.started();
    const PointRun r = run_point(spec, p, dir, case_jobs);
    ++ran;
    reporter.finished(r.ok, "sweep point " + std::to_string(p.index) + " (" + point_label(spec, p) + ") failed (exit " +
                                std::to_string(r.exit_status) + "): " + r.message);
  });
  const bool figures = options.figures && whole && !spec.figures.empty();
  result.ran = ran;
  for (std::size_t i : selected) {
    if (point_status(result.out_dir, spec.points[i]) == "failed") ++result.failed;
  }
  if (whole) {  // no point is being staged now: the staging folder goes when empty
    std::error_code ec;
    fs::remove(fs::path(result.out_dir) / "runs" / ".partial", ec);
  }
  if (whole && (options.collect || figures)) {
    const SweepTable table = collect_sweep(result.out_dir);
    if (options.collect) write_sweep_results(result.out_dir, table);
    if (figures) write_sweep_figures(spec, table, result.out_dir, options.jobs);
  }
  return result;
}

}  // namespace phd::exp
