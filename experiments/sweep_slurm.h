// SPDX-License-Identifier: BSD-3-Clause
// Submitting a sweep to Slurm (`phdlab sweep submit`): a job array whose tasks each run K points with
// `phdlab sweep run SWEEP --out DIR --index A-B`, and a collect job after it (afterany). The output
// folder is the only shared state: every write of a point is atomic and its own (sweep_run.h), so tasks
// never touch the same file. Nothing asks sacct (clusters without accounting exist): what is complete is
// read from DIR, so submitting again submits only the tasks whose points are missing or failed.
//
//   DIR/slurm/sweep.sbatch      the array script (#SBATCH --array=0-(T-1)%M, --requeue, logs %A_%a)
//   DIR/slurm/collect.sbatch    `phdlab sweep collect DIR --sweep SWEEP`
//   DIR/slurm/logs/             %A_%a.out of the tasks, collect-%j.out
//
// Arrays above the cluster's MaxArraySize (`scontrol show config`; 1001 when it cannot be asked) are
// split into several submissions of the same script, each given its task offset (PHDLAB_TASK_OFFSET).
#pragma once

#include <string>
#include <vector>

#include "experiments/sweep_spec.h"

namespace phd::exp {

struct SlurmOptions {
  std::string out_dir;                   // required
  std::string partition, time;           // empty: the cluster's defaults
  int runs_per_task = 1;                 // K
  int max_parallel = 0;                  // %M (0: no throttle)
  std::vector<std::string> sbatch_args;  // extra #SBATCH lines ("--mem=2G")
  bool dry_run = false;                  // write the scripts only
};

struct SlurmSubmission {
  std::vector<std::size_t> tasks;        // the array task ids submitted (task t runs points tK .. tK+K-1)
  std::vector<std::string> array_job_ids, collect_job_id;
  std::vector<std::string> report;       // lines for the user
};

// The array tasks' ids as Slurm's --array list: "0-3,7,9-12".
std::string array_ranges(const std::vector<std::size_t>& ids);

// The scripts' text (for tests). phdlab: the executable the nodes run.
std::string sweep_sbatch_script(const SweepSpec& spec, const SlurmOptions& options, const std::string& phdlab,
                                const std::string& sweep_path, const std::string& dir, std::size_t tasks);
std::string collect_sbatch_script(const SweepSpec& spec, const SlurmOptions& options, const std::string& phdlab,
                                  const std::string& sweep_path, const std::string& dir);

// Writes the scripts and (unless dry_run) submits the incomplete tasks and the collect job with
// `sbatch --parsable`; returns at once. Throws InputError for a bad DIR or when sbatch fails.
SlurmSubmission submit_sweep(const SweepSpec& spec, const SlurmOptions& options);

}  // namespace phd::exp
