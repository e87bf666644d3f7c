// SPDX-License-Identifier: BSD-3-Clause
// Running, resuming and collecting sweeps in-process (experiments/sweep_run.h, sweep_collect.h), and the
// Slurm scripts (sweep_slurm.h, without a cluster: tests/slurm/run.sh submits to a real one).
#include "experiments/sweep_run.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "experiments/build_info.h"
#include "experiments/sweep_collect.h"
#include "experiments/sweep_slurm.h"
#include "tests/experiments/input_error_of.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("sweep_run_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read(const fs::path& p) {
  std::ifstream f(p);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// Five short points of PD and PHD on the rod; point 2 (k = 1e9) diverges.
SweepSpec small_sweep(const fs::path& d) {
  const fs::path p = d / "small.toml";
  std::ofstream(p) << "kind = \"sweep\"\nbase = \"rod_chirp\"\n"
                      "[set.sim]\nduration_s = 10.0\n[set.robot]\ntip_masses_kg = [0.66]\n[set.controller.pd]\nb = 0.4\n"
                      "[[axis]]\nkey = \"controller.phd.k\"\nvalues = [10.0, 20.0, 1e9, 30.0, 40.0]\n"
                      "[[figure]]\nmetric = \"zeta_frf\"\n";
  return load_sweep(p.string(), 1);
}

SweepOptions quiet(const fs::path& out, int jobs) {
  SweepOptions o;
  o.out_dir = out.string();
  o.jobs = jobs;
  o.progress = false;
  return o;
}

TEST(SweepRun, RecordsFailuresGoesOnAndResumes) {
  const fs::path d = scratch("resume");
  const SweepSpec s = small_sweep(d);
  SweepOptions o = quiet(d / "out", 2);
  o.indices = {0, 1, 2};
  SweepRunResult r = run_sweep(s, o);
  EXPECT_EQ(r.ran, 3u);
  EXPECT_EQ(r.failed, 1u);
  const nlohmann::json status = nlohmann::json::parse(read(d / "out" / "runs" / s.points[2].folder() / "status.json"));
  EXPECT_EQ(status["status"], "failed");
  EXPECT_EQ(status["exit_status"], 3);
  EXPECT_EQ(status["program_version"], program_version());
  EXPECT_EQ(status["program_commit"], program_commit());  // the build's, as in summary.json
  EXPECT_NE(status["message"].get<std::string>().find("simulation failed"), std::string::npos) << status.dump();
  EXPECT_TRUE(fs::exists(d / "out" / "runs" / s.points[2].folder() / "experiment.toml"));
  EXPECT_EQ(point_status((d / "out").string(), s.points[1]), "ok");

  // A partial sweep collects: pending points have one row each.
  const SweepTable partial = collect_sweep((d / "out").string());
  std::size_t pending = 0;
  for (const auto& row : partial.rows) pending += row[partial.column("status")] == "pending";
  EXPECT_EQ(pending, 2u);

  // The whole sweep: 0-2 are complete (the failed one too), 3 and 4 run; its figure is written.
  o.indices.clear();
  o.figures = true;
  r = run_sweep(s, o);
  EXPECT_EQ(r.skipped, 3u);
  EXPECT_EQ(r.ran, 2u);
  // Done with the whole sweep: no staging folder left, and the lock file names no holder.
  EXPECT_FALSE(fs::exists(d / "out" / "runs" / ".partial"));
  EXPECT_EQ(read(d / "out" / ".sweep.lock"), "");
  EXPECT_EQ(r.failed, 1u);
  const std::string figure = read(d / "out" / "figures" / "zeta_frf_over_k.png");
  EXPECT_GT(figure.size(), 1000u);
  o.figures = false;
  o.rerun_failed = true;
  r = run_sweep(s, o);
  EXPECT_EQ(r.ran, 1u);
  EXPECT_EQ(r.skipped, 4u);
  EXPECT_FALSE(fs::exists(d / "out" / "runs" / ".partial") && !fs::is_empty(d / "out" / "runs" / ".partial"));

  // Same results whatever --jobs, and collect is idempotent.
  const std::string csv = read(d / "out" / "results.csv");
  SweepOptions serial = quiet(d / "serial", 1);
  serial.figures = true;
  run_sweep(s, serial);
  EXPECT_EQ(read(d / "serial" / "results.csv"), csv);
  EXPECT_EQ(read(d / "serial" / "figures" / "zeta_frf_over_k.png"), figure) << "the same figure whatever --jobs";
  write_sweep_results((d / "out").string(), collect_sweep((d / "out").string()));
  EXPECT_EQ(read(d / "out" / "results.csv"), csv);

  const SweepTable t = collect_sweep((d / "out").string());
  ASSERT_EQ(t.rows.size(), 4u * 2u + 1u) << "two cases per complete point, one row for the failed one";
  EXPECT_LT(t.column("zeta_frf"), t.columns.size());
  EXPECT_LT(t.column("law.k_Nm_per_rad"), t.columns.size());
  EXPECT_EQ(t.rows[0][t.column("controller.phd.k")], 10.0);
  EXPECT_EQ(t.rows[0][t.column("case")], "phd_m0.66kg");
  EXPECT_EQ(t.rows[4][t.column("status")], "failed");
}

TEST(SweepRun, ShardsCoverThePlanOnce) {
  const fs::path d = scratch("shards");
  const SweepSpec s = small_sweep(d);
  std::size_t ran = 0;
  for (int i = 0; i < 2; ++i) {
    SweepOptions o = quiet(d / "out", 1);
    o.shard = {i, 2};
    ran += run_sweep(s, o).ran;
  }
  EXPECT_EQ(ran, 5u);
  EXPECT_FALSE(fs::exists(d / "out" / "results.csv")) << "shards leave collecting to `sweep collect`";
}

TEST(SweepRun, RefusesAnotherSweepsFolder) {
  const fs::path d = scratch("other");
  const SweepSpec s = small_sweep(d);
  fs::create_directories(d / "out");
  std::ofstream(d / "out" / "manifest.csv") << "index,run_id,x\n0,0000000000000000,1\n";
  EXPECT_NE(error_of([&] { run_sweep(s, quiet(d / "out", 1)); }).find("manifest of another sweep"), std::string::npos);
  // The same points planned when the experiments resolved otherwise (another version added a key): said so.
  std::string other_ids = manifest_csv(s);
  other_ids.replace(other_ids.find(s.points[0].run_id), 16, "0123456789abcdef");
  std::ofstream(d / "out" / "manifest.csv") << other_ids;
  const std::string m = error_of([&] { run_sweep(s, quiet(d / "out", 1)); });
  EXPECT_NE(m.find("this sweep's points under other run ids"), std::string::npos) << m;
  EXPECT_NE(m.find("another phdlab version"), std::string::npos) << m;
  EXPECT_EQ(read(d / "out" / "manifest.csv"), other_ids) << "the folder is left as it was";
}

TEST(SweepRun, APartlyCheckedSweepTakesTheOtherRunIdsFromTheManifest) {
  const fs::path d = scratch("adopt");
  const SweepSpec full = small_sweep(d);
  const std::string path = (d / "small.toml").string();
  SweepSpec part = load_sweep(path, 1, [](std::size_t) { return std::vector<std::size_t>{3}; });
  EXPECT_FALSE(fully_checked(part));
  EXPECT_EQ(part.points[3].run_id, full.points[3].run_id);
  EXPECT_TRUE(part.points[0].run_id.empty());
  EXPECT_FALSE(adopt_manifest(part, (d / "none").string())) << "no manifest: check every point";
  fs::create_directories(d / "out");
  std::ofstream(d / "out" / "manifest.csv") << manifest_csv(full);
  ASSERT_TRUE(adopt_manifest(part, (d / "out").string()));
  EXPECT_EQ(manifest_csv(part), manifest_csv(full));

  std::string other = manifest_csv(full);
  other.replace(other.find(full.points[3].run_id), 16, "0123456789abcdef");  // point 3 was another experiment
  std::ofstream(d / "out" / "manifest.csv") << other;
  SweepSpec again = load_sweep(path, 1, [](std::size_t) { return std::vector<std::size_t>{3}; });
  EXPECT_NE(error_of([&] { adopt_manifest(again, (d / "out").string()); }).find("this sweep's points under other run ids"),
            std::string::npos);
}

TEST(SweepRun, IndexAndShardOptions) {
  EXPECT_EQ(parse_index_list("1,3-5,3", 10), (std::vector<std::size_t>{1, 3, 4, 5}));
  EXPECT_NE(error_of([] { parse_index_list("4-2", 10); }).find("--index '4-2'"), std::string::npos);
  EXPECT_NE(error_of([] { parse_index_list("10", 10); }).find("[0, 9]"), std::string::npos);
  EXPECT_NE(error_of([] { parse_index_list("", 10); }).find("--index"), std::string::npos);
  EXPECT_EQ(parse_shard("1/4"), (std::pair<int, int>{1, 4}));
  EXPECT_NE(error_of([] { parse_shard("4/4"); }).find("--shard"), std::string::npos);
  EXPECT_NE(error_of([] { parse_shard("x"); }).find("--shard"), std::string::npos);
}

TEST(SweepSlurm, ScriptsAndArrays) {
  EXPECT_EQ(array_ranges({0, 1, 2, 3, 7, 9, 10}), "0-3,7,9-10");
  EXPECT_EQ(array_ranges({5}), "5");
  const fs::path d = scratch("slurm");
  const SweepSpec s = small_sweep(d);
  SlurmOptions o;
  o.out_dir = (d / "out").string();
  o.runs_per_task = 2;
  o.max_parallel = 3;
  o.partition = "debug";
  o.sbatch_args = {"--mem=1G"};
  o.dry_run = true;
  const SlurmSubmission sub = submit_sweep(s, o);
  EXPECT_EQ(sub.tasks, (std::vector<std::size_t>{0, 1, 2}));
  const std::string script = read(d / "out" / "slurm" / "sweep.sbatch");
  for (const char* line : {"#SBATCH --array=0-2%3\n", "#SBATCH --requeue\n", "#SBATCH --partition=debug\n",
                           "#SBATCH --mem=1G\n", "/slurm/logs/%A_%a.out\n", "first=$(( task * 2 ))\n",
                           "if [ \"$last\" -gt 4 ]; then last=4; fi\n", "--index \"$first-$last\" --rerun-failed"}) {
    EXPECT_NE(script.find(line), std::string::npos) << line << " not in\n" << script;
  }
  EXPECT_NE(read(d / "out" / "slurm" / "collect.sbatch").find(" sweep collect "), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "out" / "manifest.csv"));

  // Points 0-1 complete: task 0 is not submitted again.
  SweepOptions run = quiet(d / "out", 1);
  run.indices = {0, 1};
  run_sweep(s, run);
  EXPECT_EQ(submit_sweep(s, o).tasks, (std::vector<std::size_t>{1, 2}));
}

}  // namespace
}  // namespace phd::exp
