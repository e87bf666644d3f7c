#include "experiments/output.h"

#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "physics/errors.h"

namespace fs = std::filesystem;

namespace phd::exp {

OutputDir::OutputDir(std::string final_path) : final_(std::move(final_path)) {
  if (final_.empty()) throw InputError("--out: expected a directory path");
  while (final_.size() > 1 && final_.back() == '/') final_.pop_back();
  std::error_code ec;
  if (fs::exists(final_, ec)) {
    if (!fs::is_directory(final_, ec) || (!fs::is_empty(final_, ec) && !fs::exists(fs::path(final_) / "summary.json"))) {
      throw InputError("--out " + final_ + ": exists and is not a PHD Lab output directory; choose another path");
    }
  }
  const fs::path parent = fs::absolute(final_).parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw InputError("--out " + final_ + ": cannot create parent directory: " + ec.message());
  temp_ = final_ + ".partial-" + std::to_string(::getpid());
  fs::remove_all(temp_, ec);
  fs::create_directory(temp_, ec);
  if (ec) throw InputError("--out " + final_ + ": cannot write there: " + ec.message());
}

OutputDir::~OutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
}

std::string OutputDir::path(const std::string& relative) const {
  const fs::path p = fs::path(temp_) / relative;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw InputError(p.string() + ": cannot create directory: " + ec.message());
  return p.string();
}

void OutputDir::write_text(const std::string& relative, std::string_view content) const {
  const std::string p = path(relative);
  std::ofstream f(p, std::ios::binary);
  f.write(content.data(), static_cast<std::streamsize>(content.size()));
  f.close();
  if (!f) throw InputError(p + ": cannot write file");
}

void OutputDir::commit() {
  std::error_code ec;
  if (fs::exists(final_, ec)) fs::remove_all(final_, ec);
  if (ec) throw InputError(final_ + ": cannot replace the earlier output: " + ec.message());
  fs::rename(temp_, final_, ec);
  if (ec) throw InputError(final_ + ": cannot move the results into place: " + ec.message());
  committed_ = true;
}

void write_file_atomically(const std::string& path, std::string_view content) {
  const std::string tmp = path + ".partial";
  {
    std::ofstream f(tmp, std::ios::binary);
    f.write(content.data(), static_cast<std::streamsize>(content.size()));
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError(path + ": cannot write file");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path + ": cannot write file");
  }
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
  for (size_t c = 0; c < t.names.size(); ++c) out += (c ? "," : "") + t.names[c];
  return out + '\n';
}

}  // namespace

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

std::atomic<bool>& interrupt_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

void throw_if_interrupted() {
  if (interrupt_flag().load(std::memory_order_relaxed)) throw SimulationError("interrupted by a signal; nothing written");
}

Progress::Progress(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled), start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() {
  if (shown_) std::fprintf(stderr, "\n");
}

void Progress::update(double fraction, std::string_view what) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < std::chrono::seconds(1)) return;
  const bool tty = ::isatty(2);
  if (shown_ && now - last_ < (tty ? std::chrono::milliseconds(200) : std::chrono::seconds(5))) return;
  last_ = now;
  shown_ = true;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::fprintf(stderr, "%s%s: %3.0f%% %.*s (%.1f s)%s", tty ? "\r" : "", label_.c_str(), 100.0 * fraction,
               static_cast<int>(what.size()), what.data(), elapsed, tty ? "\033[K" : "\n");
  if (!tty) shown_ = false;
  std::fflush(stderr);
}

}  // namespace phd::exp
