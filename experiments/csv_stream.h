// SPDX-License-Identifier: BSD-3-Clause
// Writing a CSV file row by row while a simulation produces it, so a long run never holds its time
// series in memory. The bytes are those of CsvTable::write for the same rows (header, then every number
// in shortest round-trip form, comma-separated, one line per row).
//
//   CsvStream csv(temporary_path, final_path, {"t_s", "q_rad"});   // or open_timeseries_stream (row_stream.h)
//   for (...) csv.row({t, q});       // buffered: one write per ~1 MB
//   csv.close();                     // flushes; throws InputError naming the target on a write error
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "experiments/row_stream.h"

namespace phd::exp {

// Room write_shortest needs at p: the longest form of a double is 24 characters, but it may write
// (and then not count) a few more.
inline constexpr std::size_t kShortestDoubleChars = 48;

// Writes at p exactly the characters of std::to_chars(p, p + 32, value) (shortest round-trip digits,
// fixed or scientific, whichever is shorter, fixed on a tie) and returns the end. Faster than the
// library's: the digits come from fmt's Dragonbox and the common cases (zeros among them) are laid
// out here; integers, infinities and NaN are left to std::to_chars.
char* write_shortest(char* p, double value);

class CsvStream final : public RowStream {
 public:
  // path: the file written (inside a run's temporary folder); target: the name a write error gives (the
  // file's final place, which the user knows). Writes the header line. Throws InputError if it cannot open.
  CsvStream(const std::string& path, std::string target, const std::vector<std::string>& names);
  // Closes the file without reporting (an unfinished stream belongs to a failed run, whose folder goes).
  ~CsvStream() override;
  CsvStream(const CsvStream&) = delete;
  CsvStream& operator=(const CsvStream&) = delete;

  // One row of columns() values. Throws InputError naming the target when a flush fails.
  void row(const double* values) override;
  using RowStream::row;
  // Flushes and closes. Throws InputError naming the target on any write error.
  void close() override;

  std::size_t columns() const override { return columns_; }
  const std::string& target() const override { return target_; }

 private:
  void flush();
  [[noreturn]] void fail();

  std::string target_;
  std::FILE* file_ = nullptr;
  std::size_t columns_ = 0;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  // The row being written: each number's magnitude (its bits without the sign) and where its text
  // starts in the row ([columns + 1], the last one past the row's last comma).
  static constexpr std::size_t kLookBack = 16;
  std::vector<std::uint64_t> magnitudes_;
  std::vector<std::uint32_t> starts_;
};

}  // namespace phd::exp
