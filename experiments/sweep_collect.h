// SPDX-License-Identifier: BSD-3-Clause
// Joining a sweep's manifest and its points' summaries into one table (`phdlab sweep collect DIR`).
//
// One row per point and case: index, run_id, the axis columns of manifest.csv, status ("ok", "failed",
// "pending": not run yet), message (a failed point's error), case, controller, then every scalar of
// the case's summary (nested objects flattened with dots: "fit.zeta_msd", "law.beta"; arrays and
// wall-clock timings left out), the union over all cases in name order. A point that failed or has not
// run has one row with its status and empty case columns. The table depends only on the folder's
// complete points, so collecting is idempotent and runs at any time, also on a partial sweep; numbers
// are written in their shortest round-trip form, so two sweeps of the same file give the same bytes.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace phd::exp {

struct SweepTable {
  std::vector<std::string> columns;
  std::vector<std::vector<nlohmann::json>> rows;  // [rows][columns]: number, string, bool or null (empty)
  std::string to_csv() const;
  nlohmann::json to_json() const;                 // {"columns": [...], "rows": [{column: value}, ...]}
  // The column's index, or columns.size() when absent.
  std::size_t column(const std::string& name) const;
};

// Reads DIR/manifest.csv and DIR/runs/*/{status,summary}.json. Throws InputError when DIR holds no
// manifest.csv (not a sweep folder).
SweepTable collect_sweep(const std::string& dir);

// Writes DIR/results.csv and DIR/results.json, each whole or not at all.
void write_sweep_results(const std::string& dir, const SweepTable& table);

// Parses CSV text as manifest.csv and results.csv are written (fields quoted when they hold a comma,
// quote or newline). Rows of fields, header included.
std::vector<std::vector<std::string>> parse_csv(const std::string& text);

}  // namespace phd::exp
