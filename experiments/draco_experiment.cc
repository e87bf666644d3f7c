// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/draco_experiment.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "experiments/draco_keys.h"
#include "experiments/draco_media.h"
#include "experiments/draco_summary.h"
#include "experiments/parallel.h"
#include "experiments/resources.h"
#include "physics/draco_robot.h"

namespace phd::exp {
namespace {

// The ticks a video's frames (k / fps over the duration) and a snapshot show, sorted and unique.
std::vector<std::int64_t> draco_frame_ticks(const DracoSpec& spec, const MediaSpec& media, const RunContext& ctx) {
  std::vector<std::int64_t> ticks;
  auto add = [&](double t_s) { ticks.push_back(std::max<std::int64_t>(0, std::llround(t_s / spec.dt_s))); };
  if (ctx.options.snapshot_time_s) add(*ctx.options.snapshot_time_s);
  if (ctx.out && ctx.options.video) {
    const std::int64_t frames = static_cast<std::int64_t>(std::floor(spec.duration_s * media.video.fps + 1e-9));
    for (std::int64_t k = 0; k < frames; ++k) add(static_cast<double>(k) / media.video.fps);
  }
  std::sort(ticks.begin(), ticks.end());
  ticks.erase(std::unique(ticks.begin(), ticks.end()), ticks.end());
  return ticks;
}

// Everything a run needs once the file is read.
struct DracoRun {
  RunContext& ctx;
  DracoSpec spec;
  std::shared_ptr<const physics::RobotModel> nominal;
  AnalysisJoints aj;
  MediaSpec media;
  bool record_poses = false;
  std::shared_ptr<const physics::RobotModel> drawn_model;  // with meshes, when a scene is drawn
  DracoSpec run_spec;                                       // spec, shortened for a snapshot alone
  DracoPlants plants;
  std::vector<std::int64_t> pose_ticks;
};

DracoRun read_run(RunContext& ctx) {
  Config& config = ctx.config;
  DracoRun run{ctx, read_draco_spec(config), nullptr, {}, {}, false, nullptr, {}, {}, {}};
  DracoSpec& spec = run.spec;
  run.nominal = physics::draco::load(spec.urdf_path, spec.layout_spec, false, draco_urdf_options(spec));
  run.aj = read_analysis(config, *run.nominal, spec.layout);
  run.media = read_media_spec(config, draco_keys(), draco_media_defaults());
  config.check_unknown_keys();
  run.record_poses = (ctx.out != nullptr && ctx.options.video) || ctx.options.snapshot_time_s.has_value();
  // Meshes only when a scene is drawn, read before the run (a mesh that cannot be read is refused first).
  if (run.record_poses) run.drawn_model = physics::draco::load(spec.urdf_path, spec.layout_spec, /*load_meshes=*/true, draco_urdf_options(spec));
  if (ctx.options.snapshot_time_s.has_value()) check_snapshot_time(*ctx.options.snapshot_time_s, spec.duration_s);
  // A snapshot alone (nothing written) needs the cases only up to its time; the frame is the one a full
  // run shows at that time. Not when a PD's damping is matched on the whole impulse response.
  run.run_spec = spec;
  if (ctx.options.snapshot_time_s.has_value() && ctx.out == nullptr && !spec.matched_by_overshoot()) {
    run.run_spec.duration_s = std::min(spec.duration_s, *ctx.options.snapshot_time_s + 2.0 * spec.dt_s);
  }
  run.plants = load_plants(spec, run.nominal);
  if (run.record_poses) run.pose_ticks = draco_frame_ticks(spec, run.media, ctx);
  return run;
}

// Fixed laws first; PD "impulse_overshoot" matches then search their damping scale on the first payload
// and run with it. Every case owns its World, control model and controller, so independent cases run on
// several threads (--jobs) with results identical to a serial run.
std::vector<CaseResult> run_cases(DracoRun& run, const DracoNeeds& needs) {
  DracoSpec& spec = run.spec;
  RunContext& ctx = run.ctx;
  const int nc = static_cast<int>(spec.cases.size());
  const OutputDir* csv_out = spec.write_timeseries ? ctx.out : nullptr;  // timeseries.csv, written while a case runs
  const std::vector<std::int64_t>* poses = run.record_poses ? &run.pose_ticks : nullptr;
  // Tables kept in memory (RunOptions::records): every case's timeseries rows, as the CSV has them.
  RunRecords* records = spec.write_timeseries ? ctx.options.records : nullptr;
  if (records != nullptr) {
    records->cases.assign(static_cast<std::size_t>(nc), {});
    for (int ci = 0; ci < nc; ++ci) records->cases[static_cast<std::size_t>(ci)].name = spec.cases[ci].name;
  }
  auto simulate = [&](const DracoSpec& s, int ci) {
    RecordTable* memory = records ? &records->cases[static_cast<std::size_t>(ci)].tables["timeseries"] : nullptr;
    return simulate_case(s, spec.cases[ci], run.plants.at(spec.cases[ci].payload_kg), run.nominal, needs, ctx.progress,
                         "cases", static_cast<double>(ci) / nc, static_cast<double>(ci + 1) / nc, csv_out, poses, memory);
  };
  std::vector<CaseResult> results(nc);
  std::vector<size_t> fixed, tuned;
  for (int ci = 0; ci < nc; ++ci) {
    (spec.controller_of(spec.cases[ci]).match_by == MatchBy::kImpulseOvershoot ? tuned : fixed).push_back(ci);
  }
  parallel_for(fixed, ctx.options.jobs, [&](size_t ci) { results[ci] = simulate(run.run_spec, static_cast<int>(ci)); });
  tune_overshoot_matches(spec, [&](int ci) -> const CaseResult& { return results[ci]; }, run.plants, run.nominal, needs,
                         run.aj.hip_dof, ctx.progress);
  for (size_t ci : tuned) {
    spec.cases[ci] = with_damping_scale(spec.cases[ci], spec.controller_of(spec.cases[ci]).damping_scale);
    results[ci] = simulate(spec, static_cast<int>(ci));
  }
  return results;
}

// Reference runs without the impulse (see impulse_of).
std::vector<CaseResult> reference_runs(DracoRun& run, const DracoNeeds& needs) {
  const DracoSpec& spec = run.spec;
  const int nc = static_cast<int>(spec.cases.size());
  std::vector<CaseResult> refs(spec.impulse_reference ? nc : 0);
  if (spec.disturbance != DracoDisturbance::kTorsoPitchImpulse || !spec.impulse_reference) return refs;
  DracoSpec ref_spec = spec;
  ref_spec.impulse_rad_s = 0.0;
  std::vector<size_t> all(nc);
  for (int ci = 0; ci < nc; ++ci) all[ci] = ci;
  parallel_for(all, run.ctx.options.jobs, [&](size_t ci) {
    refs[ci] = simulate_case(ref_spec, spec.cases[ci], run.plants.at(spec.cases[ci].payload_kg), run.nominal, needs,
                             run.ctx.progress, "reference runs without the impulse", static_cast<double>(ci) / nc, static_cast<double>(ci + 1) / nc, nullptr);
  });
  return refs;
}

}  // namespace

void run_draco_experiment(RunContext& ctx) {
  DracoRun run = read_run(ctx);
  const DracoSpec& spec = run.spec;
  const DracoNeeds needs(spec, run.aj, run.nominal->num_dofs);
  ctx.input_checked();
  check_memory(ctx.config.source(), draco_memory_bytes(spec, needs, run.pose_ticks.size(), run.nominal->num_dofs),
               available_memory_bytes(), spec.cases.size(), spec.duration_s, "shorten sim.duration_s or run fewer cases");
  const std::vector<CaseResult> results = run_cases(run, needs);
  const std::vector<CaseResult> refs = reference_runs(run, needs);

  const int nc = static_cast<int>(spec.cases.size());
  nlohmann::json cases = nlohmann::json::array();
  std::vector<DracoCurves> curves(nc);  // for the figures
  for (int ci = 0; ci < nc; ++ci) {
    cases.push_back(case_summary(spec, ci, results[ci], refs.empty() ? nullptr : &refs[ci], run.aj, *run.nominal,
                                 curves[ci], ctx.out));
  }
  ctx.summary["cases"] = cases;
  ctx.summary["disturbance"] = to_string(spec.disturbance);
  if (spec.disturbance == DracoDisturbance::kTorsoPitchImpulse && spec.controllers.size() >= 2) {
    ctx.summary["overshoot_by_payload"] = overshoot_by_payload(spec, cases);
  }
  write_draco_figures(ctx, run.media, run.aj.hip_name, run.aj.knee_name, run.aj.loop_names, curves);
  if (run.record_poses) {
    std::vector<std::string> labels;
    std::vector<Eigen::Vector4d> label_rgba;
    std::vector<const DracoPoseTrace*> traces;
    for (int ci = 0; ci < nc; ++ci) {
      labels.push_back(spec.cases[ci].name);
      label_rgba.push_back(draco_case_rgba(spec, ci));
      traces.push_back(&results[ci].poses);
    }
    write_draco_media(ctx, run.media, spec.duration_s, run.drawn_model, labels, label_rgba, traces);
  }
}

}  // namespace phd::exp
