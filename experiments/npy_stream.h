// SPDX-License-Identifier: BSD-3-Clause
// A .npy file (NumPy format 1.0, or 2.0 when the header needs more than 64 KiB) written row by row: one
// structured array of shape (rows,), a little-endian float64 field per column. The header goes first
// with a row count of 0, padded for any count, and is rewritten in place with the count by close(); an
// unclosed file belongs to a failed run, whose temporary folder is removed.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "experiments/row_stream.h"

namespace phd::exp {

class NpyStream final : public RowStream {
 public:
  // path: the file written; target: the name errors give. names: the fields (no quote, no backslash:
  // our column names are identifiers). Throws InputError if it cannot open or a name is unusable.
  NpyStream(const std::string& path, std::string target, const std::vector<std::string>& names);
  ~NpyStream() override;
  NpyStream(const NpyStream&) = delete;
  NpyStream& operator=(const NpyStream&) = delete;

  void row(const double* values) override;
  using RowStream::row;
  void close() override;
  std::size_t columns() const override { return columns_; }
  const std::string& target() const override { return target_; }

  // The header bytes (magic, version, length, dict, padding) for `rows` rows: the same length for any
  // rows, so close() rewrites it in place.
  static std::string header(const std::vector<std::string>& names, std::uint64_t rows);

 private:
  void flush();
  [[noreturn]] void fail();

  std::string target_;
  std::vector<std::string> names_;
  std::FILE* file_ = nullptr;
  std::size_t columns_ = 0;
  std::uint64_t rows_ = 0;
  std::vector<double> buffer_;  // [rows buffered x columns], flushed at ~1 MiB
  std::size_t used_ = 0;        // doubles in buffer_
};

}  // namespace phd::exp
