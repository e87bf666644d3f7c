// SPDX-License-Identifier: BSD-3-Clause
// A table written row by row while a simulation produces it (a case's time series), in the format the
// experiment file asks for (output.timeseries_format):
//   csv  <case>/timeseries.csv: a header line, then every number in shortest round-trip form (CsvStream);
//   npy  <case>/timeseries.npy: NumPy's format, one structured array with a little-endian float64 field
//        per column, named as the CSV's header (NpyStream): np.load(path)["q_rad"].
// Both hold the same numbers bit for bit. numpy (1.24) refuses a header over 10 000 bytes unless given
// np.load(path, max_header_size=...): about 400 columns, a robot of 45 joints or more.
//
//   auto ts = open_timeseries_stream(out, "phd_m0.66kg", {"t_s", "q_rad"}, TimeseriesFormat::kNpy);
//   for (...) ts->row({t, q});       // buffered
//   ts->close();                     // throws InputError naming the file on a write error
#pragma once

#include <cstddef>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

namespace phd::exp {

class OutputDir;

enum class TimeseriesFormat { kCsv, kNpy };

// "csv" or "npy" (the values of output.timeseries_format); the file name "timeseries.<that>".
const char* timeseries_format_name(TimeseriesFormat f);
TimeseriesFormat timeseries_format_from_name(const std::string& name);  // name: one of the two words
std::string timeseries_file_name(TimeseriesFormat f);

class RowStream {
 public:
  virtual ~RowStream() = default;
  // One row of columns() values. Throws InputError naming the target when a write fails.
  virtual void row(const double* values) = 0;
  void row(std::initializer_list<double> values) { row(values.begin()); }
  // Completes and closes the file. Throws InputError naming the target on any write error.
  virtual void close() = 0;
  virtual std::size_t columns() const = 0;
  virtual const std::string& target() const = 0;
};

// The stream for <case_dir>/timeseries.<format> in out's temporary folder, errors naming its final path.
std::unique_ptr<RowStream> open_timeseries_stream(const OutputDir& out, const std::string& case_dir,
                                                  const std::vector<std::string>& names, TimeseriesFormat format);

}  // namespace phd::exp
