// SPDX-License-Identifier: BSD-3-Clause
#include "app/sweep_cli.h"

#include <cstdio>
#include <filesystem>

#include "app/cli.h"
#include "experiments/sweep_collect.h"
#include "experiments/sweep_figure.h"
#include "experiments/sweep_run.h"
#include "experiments/sweep_slurm.h"
#include "experiments/sweep_spec.h"
#include "physics/errors.h"

namespace phd::app {

struct SweepCli {
  CLI::App* sweep = nullptr;
  CLI::App* plan = nullptr;
  CLI::App* run = nullptr;
  CLI::App* collect = nullptr;
  CLI::App* submit = nullptr;
  std::string file, dir, shard, index, collect_sweep;
  exp::SweepOptions options;
  CLI::Option* out_opt = nullptr;
  bool quiet = false;
  exp::SlurmOptions slurm;
};

namespace {

void add_plan(SweepCli& c) {
  c.plan = c.sweep->add_subcommand("plan", "Check a sweep file and print its plan (manifest.csv) without running it");
  c.plan->add_option("SWEEP", c.file, "Shipped sweep name (see `phdlab list`) or path to a sweep file")->required();
}

void add_run(SweepCli& c) {
  c.run = c.sweep->add_subcommand("run", "Run a sweep's points (resumable: complete points are skipped)");
  c.run->add_option("SWEEP", c.file, "Shipped sweep name or path to a sweep file")->required();
  c.out_opt = c.run->add_option("--out", c.options.out_dir, "Output folder (default sweeps/<name>)");
  c.run->add_option("--jobs", c.options.jobs, "Points run at once (default: one per core); same results")
      ->check(CLI::Range(1, 256));
  CLI::Option* shard = c.run->add_option("--shard", c.shard, "Only the points with index % N == I")->type_name("I/N");
  CLI::Option* index = c.run->add_option("--index", c.index, "Only these points: K, A-B or a comma list")->type_name("K");
  shard->excludes(index);
  c.run->add_flag("--quiet", c.quiet, "No progress line on stderr (failures are still printed)");
  c.run->add_flag("--rerun-failed", c.options.rerun_failed, "Run the points that failed again");
  c.run->add_flag("--force", c.options.force, "Run every selected point again");
}

void add_collect(SweepCli& c) {
  c.collect = c.sweep->add_subcommand("collect", "Join a sweep folder's points into results.csv and results.json");
  c.collect->add_option("DIR", c.dir, "The sweep's output folder")->required();
  c.collect->add_option("--sweep", c.collect_sweep, "The sweep file: also write its figures to DIR/figures");
}

void add_submit(SweepCli& c) {
  c.submit = c.sweep->add_subcommand("submit", "Submit a sweep to Slurm as a job array and a collect job");
  c.submit->add_option("SWEEP", c.file, "Shipped sweep name or path to a sweep file")->required();
  c.submit->add_option("--out", c.slurm.out_dir, "Output folder, on a file system the nodes share")->required();
  c.submit->add_option("--partition", c.slurm.partition, "Slurm partition");
  c.submit->add_option("--time", c.slurm.time, "Time limit of each array task (Slurm format, e.g. 1:00:00)");
  c.submit->add_option("--runs-per-task", c.slurm.runs_per_task, "Points per array task")->check(CLI::Range(1, 1000000));
  c.submit->add_option("--max-parallel", c.slurm.max_parallel, "Array tasks running at once (%M)")
      ->check(CLI::Range(1, 1000000));
  c.submit->add_option("--sbatch-arg", c.slurm.sbatch_args, "Extra #SBATCH argument (repeatable), e.g. --mem=2G")
      ->allow_extra_args(false);
  c.submit->add_flag("--dry-run", c.slurm.dry_run, "Only write DIR/manifest.csv and DIR/slurm/*.sbatch (the tasks need both); submit nothing");
}

int run_plan(SweepCli& c) {
  const exp::SweepSpec spec = exp::load_sweep(c.file);
  std::fputs(exp::manifest_csv(spec).c_str(), stdout);
  return kExitOk;
}

int run_run(SweepCli& c) {
  if (*c.out_opt && c.options.out_dir.empty()) throw InputError("--out: expected a folder path, got an empty string");
  if (!c.shard.empty()) c.options.shard = exp::parse_shard(c.shard);
  // A shard or index run (a Slurm task) checks only its own points, and takes the others' run ids from
  // the manifest; into a folder without one, the whole plan is checked first.
  exp::SweepPointSelection select;
  if (c.options.shard || !c.index.empty()) {
    select = [&](std::size_t count) {
      std::vector<std::size_t> which;
      if (!c.index.empty()) c.options.indices = which = exp::parse_index_list(c.index, count);
      for (std::size_t i = 0; c.options.shard && i < count; ++i) {
        if (static_cast<int>(i % c.options.shard->second) == c.options.shard->first) which.push_back(i);
      }
      return which;
    };
  }
  exp::SweepSpec spec = exp::load_sweep(c.file, c.options.jobs, select);
  if (!exp::fully_checked(spec) && !exp::adopt_manifest(spec, exp::sweep_out_dir(spec, c.options))) {
    spec = exp::load_sweep(c.file, c.options.jobs);
  }
  c.options.progress = !c.quiet;
  c.options.figures = true;  // of a whole run
  const exp::SweepRunResult r = exp::run_sweep(spec, c.options);
  std::fprintf(stderr, "sweep %s: %zu points, %zu run now, %zu complete before, %zu failed\n", spec.name.c_str(),
               r.selected, r.ran, r.skipped, r.failed);
  std::printf("%s\n", r.out_dir.c_str());
  return r.failed == 0 ? kExitOk : kExitSimulationFailed;
}

int run_collect(SweepCli& c) {
  const exp::SweepTable table = exp::collect_sweep(c.dir);
  exp::write_sweep_results(c.dir, table);
  if (!c.collect_sweep.empty()) exp::write_sweep_figures(exp::load_sweep(c.collect_sweep), table, c.dir);
  std::printf("%s\n", (std::filesystem::path(c.dir) / "results.csv").c_str());
  return kExitOk;
}

int run_submit(SweepCli& c) {
  const exp::SweepSpec spec = exp::load_sweep(c.file);
  const exp::SlurmSubmission s = exp::submit_sweep(spec, c.slurm);
  for (const auto& line : s.report) std::printf("%s\n", line.c_str());
  return kExitOk;
}

}  // namespace

std::shared_ptr<SweepCli> add_sweep_cli(CLI::App& app) {
  auto c = std::make_shared<SweepCli>();
  c->sweep = app.add_subcommand("sweep", "Parameter sweeps: plan, run (all cores, resumable), collect, submit to Slurm");
  c->sweep->require_subcommand(1);
  add_plan(*c);
  add_run(*c);
  add_collect(*c);
  add_submit(*c);
  return c;
}

bool sweep_cli_parsed(const SweepCli& cli) { return cli.sweep->parsed(); }

int run_sweep_cli(SweepCli& c) {
  if (c.plan->parsed()) return run_plan(c);
  if (c.run->parsed()) {
    try {
      return run_run(c);
    } catch (const Interrupted& e) {  // unlike `run`, the points done so far stay
      std::fprintf(stderr, "phdlab: sweep interrupted by signal %d; complete points are kept (the same command resumes)\n",
                   e.signal_number());
      return 128 + e.signal_number();
    }
  }
  if (c.collect->parsed()) return run_collect(c);
  if (c.submit->parsed()) return run_submit(c);
  return kExitBadInput;
}

}  // namespace phd::app
