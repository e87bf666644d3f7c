// Writing results safely: a run writes into a temporary sibling directory that is renamed into place
// only when the run completes; a failed or interrupted run leaves nothing at the output path.
#pragma once

#include <atomic>
#include <chrono>
#include <string>
#include <string_view>
#include <vector>

namespace phd::exp {

// Column-major table written as CSV with shortest round-trip number formatting (std::to_chars).
struct CsvTable {
  std::vector<std::string> names;              // [columns] header, units in the names
  std::vector<const std::vector<double>*> columns;  // [columns] each [rows], not owned
  void add(const std::string& name, const std::vector<double>& column);
  std::string to_string(int decimate = 1) const;  // every decimate-th row
  // Streams the table to a file (no whole-file string in memory). Throws InputError if it cannot write.
  void write(const std::string& path, int decimate = 1) const;
};

class OutputDir {
 public:
  // final_path: where the results go. Throws InputError if it exists and is not a PHD Lab output
  // (a directory holding summary.json), or if its parent cannot be written.
  explicit OutputDir(std::string final_path);
  ~OutputDir();  // removes the temporary directory unless committed
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  // Path inside the temporary directory; creates the parent folders.
  std::string path(const std::string& relative) const;
  void write_text(const std::string& relative, std::string_view content) const;
  void write_csv(const std::string& relative, const CsvTable& table, int decimate = 1) const;
  // Replaces an earlier PHD Lab output at final_path, then renames the temporary directory onto it.
  void commit();
  const std::string& final_path() const { return final_; }
  const std::string& temp_path() const { return temp_; }

 private:
  std::string final_, temp_;
  bool committed_ = false;
};

// Writes a file through "<path>.partial" and a rename, so a reader never sees half a file.
void write_file_atomically(const std::string& path, std::string_view content);

// Set by the SIGINT/SIGTERM handler that the application installs; long loops poll it.
std::atomic<bool>& interrupt_flag();
// Throws phd::SimulationError("interrupted") when the flag is set.
void throw_if_interrupted();

// A progress line on stderr, shown only once the task has run for more than a second.
class Progress {
 public:
  Progress(std::string label, bool enabled);
  ~Progress();
  void update(double fraction, std::string_view what);

 private:
  std::string label_;
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace phd::exp
