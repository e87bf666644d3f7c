// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/row_stream.h"

#include <stdexcept>

#include "experiments/csv_stream.h"
#include "experiments/npy_stream.h"
#include "experiments/output.h"

namespace phd::exp {

const char* timeseries_format_name(TimeseriesFormat f) { return f == TimeseriesFormat::kNpy ? "npy" : "csv"; }

TimeseriesFormat timeseries_format_from_name(const std::string& name) {
  if (name == "csv") return TimeseriesFormat::kCsv;
  if (name == "npy") return TimeseriesFormat::kNpy;
  throw std::logic_error("timeseries format '" + name + "': the key table allows csv and npy only");
}

std::string timeseries_file_name(TimeseriesFormat f) { return std::string("timeseries.") + timeseries_format_name(f); }

std::unique_ptr<RowStream> open_timeseries_stream(const OutputDir& out, const std::string& case_dir,
                                                  const std::vector<std::string>& names, TimeseriesFormat format) {
  const std::string relative = case_dir + "/" + timeseries_file_name(format);
  const std::string target = out.final_path() + "/" + relative;
  if (format == TimeseriesFormat::kNpy) return std::make_unique<NpyStream>(out.path(relative), target, names);
  return std::make_unique<CsvStream>(out.path(relative), target, names);
}

}  // namespace phd::exp
