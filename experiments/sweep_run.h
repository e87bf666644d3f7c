// SPDX-License-Identifier: BSD-3-Clause
// Running a sweep's points in-process, resumably, into one output folder:
//
//   DIR/manifest.csv                 the plan (sweep_spec.h), written first; a DIR holding another
//                                    sweep's manifest is refused
//   DIR/runs/<index>-<id>/           one per point, renamed into place only when complete:
//       experiment.toml, summary.json, <case>/... (as `phdlab run`), status.json
//   DIR/runs/.partial/               points being written (<index>-<id>@<host>@<pid>); removed when stale
//   DIR/.sweep.lock                  flock: a full run holds it exclusively (its PID and host written in
//                                    it), shard and index runs share it, so those cooperate by index
//   DIR/results.csv, results.json    sweep_collect.h, written at the end
//
// status.json: {"status": "ok" | "failed", "exit_status": 0 | 2 | 3 | 4 | 1 (phdlab's exit statuses), "message", "wall_time_s", "host",
// "pid", "program_version", "index", "run_id"}. A point whose folder exists is complete: run again, the
// sweep skips it (failed ones too unless rerun_failed; everything with force). kill -9 at any moment
// leaves only complete folders under runs/ and stale staging folders that the next run removes.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "experiments/sweep_spec.h"

namespace phd::exp {

struct SweepOptions {
  std::string out_dir;                       // empty: sweeps/<name>
  int jobs = 0;                              // points at once (0: one per core)
  std::optional<std::pair<int, int>> shard;  // {I, N}: the points with index % N == I
  std::vector<std::size_t> indices;          // non-empty: only these points
  bool progress = true;                      // progress line on stderr
  bool rerun_failed = false;                 // run failed points again
  bool force = false;                        // run every selected point again
  bool collect = true;                       // write results.csv and results.json at the end (of a
                                             // whole run; shards and indices leave it to `collect`)
  bool figures = false;                      // and the sweep's figures (DIR/figures, sweep_figure.h),
                                             // from the same collected table
};

struct SweepRunResult {
  std::string out_dir;
  std::size_t selected = 0;  // points selected (all, a shard, or the indices)
  std::size_t ran = 0;       // run by this call
  std::size_t skipped = 0;   // complete before this call
  std::size_t failed = 0;    // selected points whose status is failed at the end
};

// The output folder of a sweep run.
std::string sweep_out_dir(const SweepSpec& spec, const SweepOptions& options);

// Checks that DIR may receive this sweep: absent, an empty folder, or a folder holding this very plan
// (manifest.csv). Throws InputError otherwise; creates nothing.
void check_sweep_dir(const SweepSpec& spec, const std::string& dir);

// Completes a sweep loaded with a point selection (load_sweep's `select`) from DIR/manifest.csv: the
// unchecked points take their run ids from it. Returns false when DIR holds no manifest (load every
// point then). Throws InputError when the manifest is another sweep's (header, point count, a value or
// a checked point's run id differs).
bool adopt_manifest(SweepSpec& spec, const std::string& dir);

// Runs the selected points that are not complete, `jobs` at once; a point that fails is recorded
// (status.json) and printed at once, and the sweep goes on. Throws InputError for a bad DIR or a DIR
// in use by another run (before running anything), phd::Interrupted when a signal stopped it.
SweepRunResult run_sweep(const SweepSpec& spec, const SweepOptions& options);

// Parses --index: "7", "4-9", "1,3,8-10"; each index < count. Throws InputError naming --index.
std::vector<std::size_t> parse_index_list(const std::string& text, std::size_t count);
// Parses --shard "I/N" (0 <= I < N). Throws InputError naming --shard.
std::pair<int, int> parse_shard(const std::string& text);

// The folders' state: "ok", "failed" or "" (not run yet), from DIR/runs/<folder>/status.json.
std::string point_status(const std::string& dir, const SweepPoint& point);

}  // namespace phd::exp
