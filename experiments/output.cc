// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/output.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "physics/errors.h"
#include "physics/output_file.h"

namespace fs = std::filesystem;

namespace phd::exp {

namespace {

std::string normalised(std::string p) {
  if (p.empty()) return p;
  std::string n = fs::path(p).lexically_normal().string();
  while (n.size() > 1 && n.back() == '/') n.pop_back();
  return n.empty() ? "." : n;
}

std::string errno_text() { return std::strerror(errno); }

// "<parent>/<name><suffix>", or a hashed name when name plus the suffix (and a PID) would not fit.
fs::path sibling(const fs::path& target, const std::string& suffix) {
  const std::string name = target.filename().string();
  if (name_fits(name, suffix.size() + 12)) return target.parent_path() / (name + suffix);
  return target.parent_path() / (".phdlab-" + hex_hash(name) + suffix);
}

fs::path lock_file_for(const fs::path& target) {
  const std::string name = target.filename().string();
  if (name_fits(name, 7)) return target.parent_path() / ("." + name + ".lock");
  return target.parent_path() / (".phdlab-" + hex_hash(name) + ".lock");
}

// Relative path -> size of every regular file below dir; false (with the first offender) if dir holds
// anything else than folders and regular files.
bool list_files(const fs::path& dir, std::map<std::string, std::uintmax_t>& files, std::string& offender) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const fs::file_status st = it->symlink_status(ec);
    const std::string rel = fs::relative(it->path(), dir, ec).string();
    if (fs::is_directory(st)) {
      if (fs::is_empty(it->path(), ec)) {  // PHD Lab makes folders only for the files it writes
        offender = rel + " (an empty folder)";
        return false;
      }
      continue;
    }
    if (!fs::is_regular_file(st)) {
      offender = rel + " (not a regular file)";
      return false;
    }
    files[rel] = it->file_size(ec);
  }
  if (ec) {
    offender = "(cannot be read: " + ec.message() + ")";
    return false;
  }
  return true;
}

// The files an earlier run's marker lists, or nullopt when there is no readable marker.
std::optional<std::map<std::string, std::uintmax_t>> marker_files(const fs::path& dir) {
  std::ifstream f(dir / OutputDir::kMarkerFile);
  if (!f) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(f);
    std::map<std::string, std::uintmax_t> out;
    for (const auto& [name, size] : j.at("files").items()) out[name] = size.get<std::uintmax_t>();
    return out;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

bool is_same_or_ancestor(const fs::path& dir, const fs::path& of) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(dir, ec);
  if (ec) return false;
  const fs::path b = fs::weakly_canonical(of, ec);
  if (ec) return false;
  auto ai = a.begin(), bi = b.begin();
  for (; ai != a.end() && bi != b.end(); ++ai, ++bi) {
    if (ai->empty()) break;  // a trailing separator
    if (*ai != *bi) return false;
  }
  return ai == a.end() || ai->empty();
}

bool pid_alive(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

}  // namespace

void check_replaceable_output(const std::string& target, const std::string& what) {
  if (target.empty()) throw InputError(what + ": expected a folder path, got an empty string");
  const std::string t = what + " " + target;
  std::error_code ec;
  if (is_same_or_ancestor(target, fs::current_path(ec))) {
    throw InputError(t + ": is the current folder or one of its ancestors; choose a new folder for the results");
  }
  struct stat st{};
  if (::lstat(target.c_str(), &st) != 0) return;  // absent: fine
  if (S_ISLNK(st.st_mode)) throw InputError(t + ": is a symbolic link; choose a new folder for the results");
  if (!S_ISDIR(st.st_mode)) throw InputError(t + ": exists and is not a folder; choose a new folder for the results");
  std::map<std::string, std::uintmax_t> present;
  std::string offender;
  if (!list_files(target, present, offender)) {
    throw InputError(t + ": holds " + offender + ", which PHD Lab did not write; not replaced: choose another folder");
  }
  if (fs::is_empty(target, ec)) return;
  const auto listed = marker_files(target);
  if (!listed) {
    throw InputError(t + ": exists and is not a PHD Lab output (no " + OutputDir::kMarkerFile +
                     "); not replaced: choose another folder, or remove it yourself");
  }
  for (const auto& [name, size] : present) {
    if (name == OutputDir::kMarkerFile) continue;
    const auto it = listed->find(name);
    if (it == listed->end()) {
      throw InputError(t + ": holds " + name + ", which PHD Lab did not write; not replaced: choose another folder");
    }
    if (it->second != size) {
      throw InputError(t + ": " + name + " was changed since PHD Lab wrote it; not replaced: choose another folder");
    }
  }
}

OutputDir::OutputDir(std::string final_path, Existing existing)
    : final_(normalised(std::move(final_path))), existing_(existing) {
  if (final_.empty()) throw InputError("--out: expected a folder path, got an empty string");
  if (existing_ == Existing::kReplaceOwn) check_replaceable_output(final_, "--out");
  // The nearest existing ancestor must be a writable folder, or open() could not create the target.
  fs::path p = fs::absolute(final_).parent_path();
  std::error_code ec;
  while (!p.empty() && p != p.root_path() && !fs::exists(fs::symlink_status(p, ec))) p = p.parent_path();
  if (!fs::is_directory(p, ec) || ::access(p.c_str(), W_OK) != 0) {
    throw InputError("--out " + final_ + ": cannot write there: " + p.string() + " is not a writable folder");
  }
}

OutputDir::~OutputDir() {
  std::error_code ec;
  if (!committed_ && !temp_.empty()) fs::remove_all(temp_, ec);
  release_lock();
}

void OutputDir::release_lock() const {
  if (lock_fd_ < 0) return;
  ::unlink(lock_path_.c_str());  // while still holding it: see try_lock()
  ::close(lock_fd_);
  lock_fd_ = -1;
}

// flock on the lock file. A holder unlinks it before closing, so a lock won on an unlinked file (the
// path now names another file or none) is given up and tried again.
bool OutputDir::try_lock(const std::string& target) const {
  const fs::path lock = lock_file_for(target);
  for (int attempt = 0; attempt < 20; ++attempt) {
    const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0) throw InputError("--out " + target + ": cannot create the lock " + lock.string() + ": " + errno_text());
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      ::close(fd);
      if (existing_ == Existing::kPickFreshName) return false;
      const std::string holder = n > 0 ? "PID " + std::string(buf, static_cast<size_t>(n)) : "another process";
      throw InputError("--out " + target + ": another phdlab run (" + holder +
                       ") is writing there; wait for it to finish or choose another --out");
    }
    struct stat by_fd{}, by_path{};
    if (::fstat(fd, &by_fd) == 0 && ::stat(lock.c_str(), &by_path) == 0 && by_fd.st_ino == by_path.st_ino &&
        by_fd.st_dev == by_path.st_dev) {
      const std::string pid = std::to_string(::getpid());
      if (::ftruncate(fd, 0) == 0 && ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
        // The PID only makes the message of a second run friendlier.
      }
      lock_fd_ = fd;
      lock_path_ = lock.string();
      return true;
    }
    ::close(fd);
  }
  throw InputError("--out " + target + ": cannot take the lock " + lock.string());
}

void OutputDir::remove_stale_partials() const {
  const fs::path target(final_);
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const std::string prefix = sibling(target, ".partial-").filename().string();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid = name.substr(prefix.size());
    if (pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9) continue;
    if (pid_alive(std::stol(pid))) continue;
    std::error_code rm;
    fs::remove_all(e.path(), rm);
  }
}

void OutputDir::lock_and_prepare(const std::string& target) const {
  final_ = target;
  remove_stale_partials();
  temp_ = sibling(fs::path(final_), ".partial-" + std::to_string(::getpid())).string();
  std::error_code ec;
  fs::remove_all(temp_, ec);
  fs::create_directory(temp_, ec);
  if (ec) throw InputError("--out " + final_ + ": cannot write there: " + ec.message());
}

void OutputDir::open() const {
  if (is_open()) return;
  std::error_code ec;
  const fs::path parent = fs::absolute(final_).parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw InputError("--out " + final_ + ": cannot create the folder " + parent.string() + ": " + ec.message());
  if (existing_ == Existing::kReplaceOwn) {
    try_lock(final_);
    check_replaceable_output(final_, "--out");  // again, now that no other run can change it
    lock_and_prepare(final_);
    return;
  }
  const std::string base = final_;
  for (int n = 1; n <= 1000; ++n) {
    const std::string candidate = n == 1 ? base : base + "-" + std::to_string(n);
    if (fs::exists(fs::symlink_status(candidate, ec))) continue;
    if (!try_lock(candidate)) continue;
    if (fs::exists(fs::symlink_status(candidate, ec))) {  // created between the look and the lock
      release_lock();
      continue;
    }
    lock_and_prepare(candidate);
    return;
  }
  throw InputError(base + ": a thousand results of that name already exist; give --out");
}

std::string OutputDir::path(const std::string& relative) const {
  open();
  const fs::path p = fs::path(temp_) / relative;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw InputError(final_ + ": cannot create folder " + relative + ": " + ec.message());
  return p.string();
}

void OutputDir::write_text(const std::string& relative, std::string_view content) const {
  const std::string p = path(relative);
  std::ofstream f(p, std::ios::binary);
  f.write(content.data(), static_cast<std::streamsize>(content.size()));
  f.close();
  if (!f) throw InputError((fs::path(final_) / relative).string() + ": cannot write file (disk full?)");
}

void OutputDir::commit() {
  open();
  std::map<std::string, std::uintmax_t> files;
  std::string offender;
  if (!list_files(temp_, files, offender)) throw std::logic_error("OutputDir: the run wrote " + offender);
  nlohmann::json marker;
  marker["written_by"] = "phdlab";
  marker["note"] = "PHD Lab replaces this folder only while it holds just these files, unchanged";
  marker["files"] = files;
  write_text(kMarkerFile, marker.dump(2) + "\n");
  if (existing_ == Existing::kReplaceOwn) check_replaceable_output(final_, "--out");
  struct stat st{};
  if (::lstat(final_.c_str(), &st) == 0) {
    // Exchange the two folders in one step, then remove the earlier results (now at temp_).
    if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) != 0) {
      throw InputError("--out " + final_ + ": cannot replace the earlier output: " + errno_text());
    }
    committed_ = true;
    std::error_code ec;
    fs::remove_all(temp_, ec);
    release_lock();
    return;
  }
  if (std::rename(temp_.c_str(), final_.c_str()) != 0) {
    throw InputError("--out " + final_ + ": cannot move the results into place: " + errno_text());
  }
  committed_ = true;
  release_lock();
}

void CsvTable::add(const std::string& name, const std::vector<double>& column) {
  if (!columns.empty() && column.size() != columns.front()->size()) {
    throw std::logic_error("CsvTable: column '" + name + "' has a different length");
  }
  names.push_back(name);
  columns.push_back(&column);
}

namespace {

// Formats rows [begin, end) into buf (large enough: 25 bytes per number plus a newline per row).
char* format_rows(const CsvTable& t, size_t begin, size_t end, int decimate, char* p) {
  for (size_t r = begin; r < end; r += decimate) {
    for (size_t c = 0; c < t.columns.size(); ++c) {
      p = std::to_chars(p, p + 32, (*t.columns[c])[r]).ptr;
      *p++ = ',';
    }
    p[-1] = '\n';
  }
  return p;
}

std::string header(const CsvTable& t) {
  std::string out;
  for (size_t c = 0; c < t.names.size(); ++c) {
    if (c) out += ',';
    out += csv_field(t.names[c]);
  }
  return out + '\n';
}

}  // namespace

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string CsvTable::to_string(int decimate) const {
  if (decimate < 1) decimate = 1;
  std::string out = header(*this);
  if (columns.empty()) return out;
  const size_t rows = columns.front()->size(), start = out.size();
  out.resize(start + (rows / decimate + 1) * (columns.size() * 25 + 1));
  char* end = format_rows(*this, 0, rows, decimate, out.data() + start);
  out.resize(end - out.data());
  return out;
}

void CsvTable::write(const std::string& path, int decimate) const {
  if (decimate < 1) decimate = 1;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw InputError(path + ": cannot write file");
  const std::string head = header(*this);
  bool ok = std::fwrite(head.data(), 1, head.size(), f) == head.size();
  const size_t rows = columns.empty() ? 0 : columns.front()->size();
  const size_t chunk = 4096 * static_cast<size_t>(decimate);  // rows per write
  std::vector<char> buf((chunk / decimate + 1) * (columns.size() * 25 + 1));
  for (size_t r = 0; ok && r < rows; r += chunk) {
    char* end = format_rows(*this, r, std::min(rows, r + chunk), decimate, buf.data());
    ok = std::fwrite(buf.data(), 1, end - buf.data(), f) == static_cast<size_t>(end - buf.data());
  }
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) throw InputError(path + ": cannot write file (disk full?)");
}

void OutputDir::write_csv(const std::string& relative, const CsvTable& table, int decimate) const {
  table.write(path(relative), decimate);
}

std::atomic<int>& interrupt_signal() {
  static std::atomic<int> sig{0};
  return sig;
}

void throw_if_interrupted() {
  if (const int sig = interrupt_signal().load(std::memory_order_relaxed)) throw Interrupted(sig);
}

Progress::Progress(std::string label, bool enabled, std::chrono::steady_clock::duration first_after)
    : label_(std::move(label)),
      enabled_(enabled),
      first_after_(first_after),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() {
  if (open_line_) std::fprintf(stderr, "\n");
}

void Progress::update(double fraction, std::string_view what) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  show(fraction, what);
}

void Progress::update_share(std::string_view phase, double lo, double hi, double fraction, std::string_view what) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = shares_.find(phase);
  if (it == shares_.end()) it = shares_.emplace(std::string(phase), std::map<double, double>{}).first;
  it->second[lo] = (hi - lo) * std::clamp(fraction, 0.0, 1.0);
  double done = 0.0;
  for (const auto& [share_lo, part] : it->second) done += part;
  std::string line(phase);
  line += ", ";
  line += what;
  show(done, line);
}

void Progress::show(double fraction, std::string_view what) {
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < first_after_) return;
  const bool tty = ::isatty(2);
  if (printed_ && now - last_ < (tty ? std::chrono::milliseconds(200) : std::chrono::seconds(5))) return;
  last_ = now;
  printed_ = true;
  open_line_ = tty;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::fprintf(stderr, "%s%s: %3.0f%% %.*s (%.1f s)%s", tty ? "\r" : "", label_.c_str(), 100.0 * fraction,
               static_cast<int>(what.size()), what.data(), elapsed, tty ? "\033[K" : "\n");
  std::fflush(stderr);
}

}  // namespace phd::exp
