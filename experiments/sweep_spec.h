// SPDX-License-Identifier: BSD-3-Clause
// Sweep files: a base experiment, fixed overrides and axes, planned into points before anything runs.
//
//   name = "rod_inertia_sweep"
//   kind = "sweep"
//   base = "rod_chirp"              # shipped experiment name, or a path (relative: to this file's folder)
//   mode = "grid"                   # "grid" (cartesian, first axis outermost), "zip" (parallel lists) or
//                                   # "random" (n points, seeded: uniform, or log-uniform for scale = "log")
//   seed = 1                        # the sweep's seed (random mode; repeats' derived seeds)
//   repeats = 1                     # each point this many times; > 1: seed = derived(sweep seed, index)
//   timeseries = false              # per-case timeseries.csv (output.timeseries of the base)
//   [set]                           # fixed overrides, in the base's layout: [set.controller.pd] b = 0.5
//   [[axis]]
//   key = "robot.tip_masses_kg"     # a key of the base's key table (`phdlab keys BASE`)
//   from = 0.2; to = 10.0; num = 12; scale = "log"     # or: values = [0.2, 1.0, 5.0]
//   [[figure]]                      # figures/<metric>_over_<axis>.png and .svg
//   metric = "zeta_frf"; axis = "robot.tip_masses_kg"; theory = true
//
// A point is exactly `phdlab run BASE --set k=v ...` with the [set] overrides, then the point's axis
// values (a number for an array key such as robot.tip_masses_kg becomes a one-element array), then
// seed=... when repeats > 1. Every point is read and checked by the base's own reader (its key table)
// when the sweep is loaded, so a bad key or value anywhere is one InputError line before anything runs.
// The run id of a point is a hash of its resolved experiment (every key read, defaults included).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "experiments/output.h"

namespace phd::exp {

enum class SweepMode { kGrid, kZip, kRandom };

struct SweepAxis {
  std::string key;                   // dotted key of the base experiment
  std::vector<std::string> values;   // TOML text of each value (grid and zip; random: choices if not a range)
  bool is_range = false;             // from/to/num given (random mode draws from [from, to])
  double from = 0.0, to = 0.0;
  bool log = false;                  // scale = "log"
};

struct SweepPoint {
  std::size_t index = 0;
  std::vector<std::string> values;     // [axes] TOML text of each axis value
  int repeat = 0;                      // 0 .. repeats - 1
  std::int64_t seed = -1;              // the derived seed when repeats > 1, else -1 (the base's seed)
  std::vector<std::string> overrides;  // "key=value": [set], then the axes, then seed
  std::string resolved_toml;           // the point's experiment as read by the base's reader
  std::string run_id;                  // 16 hex digits: hash of resolved_toml (without its Source line)
  std::string folder() const;          // "<index>-<run_id>"
};

struct SweepFigure {
  std::string metric;                  // a scalar of each case's summary ("zeta_frf", "fit.zeta_msd")
  std::string axis;                    // along x: an axis key, or a scalar column of results.csv ("payload_kg")
  bool theory = true;                  // PD: b / (2 sqrt(k J)); PHD: beta / pi (when the metric is a zeta)
  std::string title = "";              // empty: "NAME: metric over axis"
  std::string x_label = "";            // empty: the axis
  std::string y_label = "";            // empty: the metric
};

struct SweepSpec {
  std::string path;                    // the sweep file
  std::string name, description;
  std::string base;                    // the base experiment file (resolved path)
  std::string base_kind;               // "rod", "draco"
  SweepMode mode = SweepMode::kGrid;
  std::int64_t seed = 1;
  std::int64_t n = 0;                  // random mode: points
  int repeats = 1;
  bool timeseries = false;
  std::vector<std::string> fixed;      // [set] as "key=value"
  std::vector<SweepAxis> axes;
  std::vector<SweepFigure> figures;
  std::vector<SweepPoint> points;      // the plan, in index order
};

// Which points load_sweep checks with the base's reader, given their count (the rest are planned, with
// an empty run id: a Slurm task checks its own K points, not the whole sweep; see adopt_manifest()).
using SweepPointSelection = std::function<std::vector<std::size_t>(std::size_t count)>;

// A shipped sweep's name or a path to a sweep file, as resolve_experiment does for experiments.
std::string resolve_sweep(const std::string& name_or_path);
// The base experiment file of the sweep file at sweep_path (resolved as load_sweep resolves it), without
// planning its points. Throws InputError as load_sweep does for a bad base.
std::string sweep_base(const std::string& sweep_path);
// Where a relative path among a point's overrides ([set], axis values) is looked for: the sweep file's
// folder (RunOptions::overrides_dir), the same when the points are checked and when they run.
std::string sweep_overrides_dir(const SweepSpec& spec);

// Reads the sweep file, plans its points and checks every one with the base's reader (on `jobs`
// threads, 0: one per core; the result does not depend on it). Throws InputError (one line naming the
// sweep file and the key, the axis value or the point) for any bad input.
SweepSpec load_sweep(const std::string& name_or_path, int jobs = 0, const SweepPointSelection& select = {});

// True when every point was checked (has its run id).
bool fully_checked(const SweepSpec& spec);

// The plan as CSV: index, run_id, one column per axis key (TOML text of the value), and repeat and
// seed when repeats > 1. Same file, same text. Needs a fully checked sweep.
std::string manifest_csv(const SweepSpec& spec);

// The seed of point `index` when the sweep repeats points: a hash of the sweep's seed and the index,
// in [0, 2^31).
std::int64_t derived_seed(std::int64_t sweep_seed, std::size_t index);

// csv_field: experiments/output.h.

}  // namespace phd::exp
