// SPDX-License-Identifier: BSD-3-Clause
// Running an experiment file end to end: resolve it, read it, dispatch on its `kind`, write the outputs.
//
//   phd::exp::RunOptions opt;  opt.overrides = {"controller.phd.beta=0.3"};
//   phd::exp::RunOutcome r = phd::exp::run_experiment("rod_chirp", opt);   // r.summary is summary.json
//
// Every experiment file has the top-level keys  name, description, kind, seed.
// Outputs in the run directory: experiment.toml (resolved), summary.json, per-case folders.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "experiments/config.h"
#include "experiments/output.h"

namespace phd::exp {

// Root of the shipped experiments/ and assets/: $PHDLAB_DATA_DIR; else, for an installed program
// (<prefix>/bin/phdlab), <prefix>/share/phdlab when it holds experiments/; else the source tree it was
// built from.
std::string data_dir();
// data_dir() for a given $PHDLAB_DATA_DIR (null or empty: unset) and path of the running program (empty:
// unknown).
std::string find_data_dir(const char* env_data_dir, const std::string& executable);
// An experiment name ("rod_chirp") or a path to a TOML file. Throws InputError listing shipped names.
std::string resolve_experiment(const std::string& name_or_path);
// A path from an experiment file: absolute; else, when an override gave it, relative to the override's
// folder (Config::override_dir) if it exists there; else relative to the experiment file's folder; else
// to data_dir(). Found in the first two, the absolute path is recorded in the resolved experiment.
// Throws InputError naming the key when nothing exists.
std::string resolve_data_path(Config& config, const std::string& key, const std::string& path);
// Where a robot's meshes are looked for (physics::UrdfLoadOptions): `robot.package_path` of `table`,
// read only when given (so a shipped file's resolved form is unchanged), relative entries made relative
// to the experiment file's folder (or the override's) and recorded absolute; and the data roots of relative mesh paths (that folder, data_dir()).
std::vector<std::string> read_package_path(Config& config, const KeyTable& table);
std::vector<std::string> mesh_data_roots(const Config& config);

struct ExperimentInfo {
  std::string name, description, path;
};
// Throws InputError when the data root has no experiments/ folder.
std::vector<ExperimentInfo> list_experiments();

// Results kept in memory for a caller that reads them without files (the Python module): per case,
// named tables of named columns ("timeseries": the timeseries.csv columns at every sample the file
// keeps; "frf", "cycles", "loops": as the CSV files). Rod runs fill all four, DRACO runs "timeseries".
struct RecordTable {
  std::vector<std::string> names;              // [columns], units in the names
  std::vector<std::vector<double>> columns;    // [columns][rows]
};
struct CaseRecords {
  std::string name;                            // the case's folder name
  std::map<std::string, RecordTable> tables;
};
struct RunRecords {
  std::vector<CaseRecords> cases;              // in case order; each case's slot written by one thread
};

struct RunOptions {
  std::vector<std::string> overrides;     // "dotted.key=value"
  std::string overrides_dir;              // relative paths in overrides: looked for here first (empty: the current directory)
  std::optional<std::uint64_t> seed;      // overrides the file's seed
  std::string out_dir;                    // empty: runs/<name>-<timestamp>
  bool progress = true;                   // progress line on stderr for runs over a second
  bool figures = true;                    // figures/*.png and *.svg
  bool video = false;                     // video.mp4
  std::optional<double> snapshot_time_s;  // `phdlab snapshot`: one frame of the scene at this sim time [s]
  std::string snapshot_path;              //   written to this PNG
  bool write_outputs = true;              // false: compute the summary only (benchmarks, tests)
  int jobs = 0;                           // cases run on this many threads (0: one per core); same results
  RunRecords* records = nullptr;          // filled with the run's tables when given (see RunRecords)
  bool check_only = false;                // read and check every key and load the models, then stop before
                                          // simulating or writing: RunOutcome::resolved_toml only (sweeps)
};

struct RunOutcome {
  std::string out_dir;                    // where the results are (empty when write_outputs is false)
  nlohmann::json summary;
  std::string resolved_toml;              // the experiment as run: every key read, with its value
};

// Thrown by RunContext::input_checked() under RunOptions::check_only; run_experiment() catches it.
struct InputCheckedStop {};

// What a runner gets: the experiment file (top-level keys already read), the output directory, options.
struct RunContext {
  Config& config;
  OutputDir* out;                         // null when outputs are not written
  const RunOptions& options;
  std::string name;
  std::uint64_t seed = 0;
  Progress& progress;
  nlohmann::json summary = nlohmann::json::object();  // the runner fills "cases" and anything else

  // A runner calls this once every key is read and checked and its models load: only then is the
  // output folder created (and locked). Bad input thus leaves nothing behind.
  void input_checked() const {
    if (options.check_only) throw InputCheckedStop{};
    if (out != nullptr) out->open();
  }
};

using Runner = void (*)(RunContext&);
// The runner for an experiment kind ("rod", ...), or null. Defined in registry.cc.
Runner find_runner(const std::string& kind);
std::vector<std::string> runner_kinds();
// The key table of a kind (throws std::logic_error for an unknown kind: check with runner_kinds()).
const KeyTable& key_table(const std::string& kind);
// The `kind` of an experiment file (InputError when it is missing or unknown).
std::string experiment_kind(const std::string& path);

// Throws InputError (exit 2) for bad input and SimulationError (exit 3) when a simulation fails.
RunOutcome run_experiment(const std::string& name_or_path, const RunOptions& options);

}  // namespace phd::exp
