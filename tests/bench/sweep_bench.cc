// SPDX-License-Identifier: BSD-3-Clause
// Sweeps (issue 14): rod_inertia_sweep's throughput on 1 and 2 threads (points_per_s), and the sweep's
// own cost per point — planning (reading and checking the point with the base's reader, hashing), the
// point's folder (staging, status.json, rename) and collecting — beside a bare run_experiment of the
// same trivial point (2 ticks, no excitation), so that the difference is what the sweep adds.
#include <benchmark/benchmark.h>

#include <time.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "experiments/experiment.h"
#include "experiments/sweep_collect.h"
#include "experiments/sweep_run.h"
#include "experiments/sweep_spec.h"

namespace {

namespace fs = std::filesystem;
using namespace phd::exp;

constexpr int kTrivialPoints = 50;

// Wall and process CPU time (all threads) over a benchmark's loop, reported per point.
class PointClock {
 public:
  PointClock() : wall0_(std::chrono::steady_clock::now()), cpu0_(cpu_s()) {}
  void report(benchmark::State& state, double points) const {
    const double n = points * static_cast<double>(state.iterations());
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    state.counters["wall_ms_per_point"] = 1e3 * wall / n;
    state.counters["cpu_ms_per_point"] = 1e3 * (cpu_s() - cpu0_) / n;
    state.counters["points_per_s"] = n / wall;
  }

 private:
  static double cpu_s() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  std::chrono::steady_clock::time_point wall0_;
  double cpu0_;
};

fs::path bench_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("phdlab_sweep_bench_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void remove_bench_dir(const fs::path& d) {
  std::error_code ec;
  fs::remove_all(d, ec);
  fs::remove(d.parent_path(), ec);  // once empty
}

// kTrivialPoints points of 2 ticks each: what remains of a point is overhead.
std::string trivial_sweep(const fs::path& d) {
  const fs::path p = d / "trivial.toml";
  std::ofstream(p) << "kind = \"sweep\"\nbase = \"rod_chirp\"\n"
                      "[set.sim]\nduration_s = 0.002\n[set.excitation]\ntype = \"none\"\ntime_s = 0.0\nwidth_s = 0.001\n"
                      "[set.reference]\nstep_time_s = 0.001\n[set.controller.pd]\nb = 0.4\n"
                      "[[axis]]\nkey = \"controller.phd.k\"\nfrom = 10.0\nto = 30.0\nnum = "
                   << kTrivialPoints << "\n";
  return p.string();
}

void BM_SweepRodInertia(benchmark::State& state) {
  const int jobs = static_cast<int>(state.range(0));
  const SweepSpec spec = load_sweep("rod_inertia_sweep");
  const fs::path d = bench_dir("inertia");
  const PointClock clock;
  for (auto _ : state) {
    SweepOptions o;
    o.out_dir = (d / "out").string();
    o.jobs = jobs;
    o.progress = false;
    o.force = true;
    run_sweep(spec, o);
  }
  clock.report(state, static_cast<double>(spec.points.size()));
  remove_bench_dir(d);
}
BENCHMARK(BM_SweepRodInertia)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void BM_SweepPlanPerPoint(benchmark::State& state) {
  const fs::path d = bench_dir("plan");
  const std::string path = trivial_sweep(d);
  const PointClock clock;
  for (auto _ : state) benchmark::DoNotOptimize(load_sweep(path, 1));
  clock.report(state, kTrivialPoints);
  remove_bench_dir(d);
}
BENCHMARK(BM_SweepPlanPerPoint)->Unit(benchmark::kMillisecond)->UseRealTime();

// The trivial points through run_sweep (one thread), and the same points through run_experiment alone.
void BM_SweepTrivialPoints(benchmark::State& state) {
  const bool in_sweep = state.range(0) != 0;
  const fs::path d = bench_dir(in_sweep ? "points_sweep" : "points_bare");
  const SweepSpec spec = load_sweep(trivial_sweep(d), 1);
  const PointClock clock;
  for (auto _ : state) {
    if (in_sweep) {
      SweepOptions o;
      o.out_dir = (d / "out").string();
      o.jobs = 1;
      o.progress = false;
      o.force = true;
      o.collect = false;
      run_sweep(spec, o);
    } else {
      for (const SweepPoint& p : spec.points) {
        RunOptions r;
        r.overrides = p.overrides;
        r.out_dir = (d / "out" / p.folder()).string();
        r.progress = false;
        r.figures = false;
        r.jobs = 1;
        run_experiment(spec.base, r);
      }
    }
  }
  clock.report(state, kTrivialPoints);
  remove_bench_dir(d);
}
BENCHMARK(BM_SweepTrivialPoints)->ArgName("in_sweep")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SweepCollectPerPoint(benchmark::State& state) {
  const fs::path d = bench_dir("collect");
  const SweepSpec spec = load_sweep(trivial_sweep(d), 1);
  SweepOptions o;
  o.out_dir = (d / "out").string();
  o.progress = false;
  o.collect = false;
  run_sweep(spec, o);
  const PointClock clock;
  for (auto _ : state) write_sweep_results(o.out_dir, collect_sweep(o.out_dir));
  clock.report(state, kTrivialPoints);
  remove_bench_dir(d);
}
BENCHMARK(BM_SweepCollectPerPoint)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
