// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/rod_experiment.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <map>
#include <stdexcept>

#include "experiments/parallel.h"
#include "experiments/resources.h"
#include "experiments/rod_keys.h"
#include "experiments/rod_media.h"

namespace phd::exp {

std::uint64_t rod_memory_bytes(const RodSpec& spec, int running, bool figures, std::int64_t frames) {
  const std::uint64_t n = static_cast<std::uint64_t>(std::max<std::int64_t>(0, rod_steps(spec)));
  // Per running case, bytes per sample: chirp runs keep dq and tau_controller and, while the FRF is
  // computed, the chirp torque, a copy of each record and the two transforms (40); step and impulse
  // runs keep q.
  std::uint64_t per_sample = 0;
  if (spec.excitation == RodExcitation::kChirp) per_sample += 16 + 40;
  if (spec.reference == RodReference::kStep || spec.excitation == RodExcitation::kImpulse) per_sample += 8;
  // Per case kept: FRF bins (f and complex h), chirp cycles, figure series, frame states.
  const double band_hz = spec.excitation == RodExcitation::kChirp ? spec.chirp.f1_hz - spec.chirp.f0_hz : 0.0;
  const std::uint64_t bins = static_cast<std::uint64_t>(band_hz * spec.duration_s) + 1;
  const std::uint64_t cycles = static_cast<std::uint64_t>(spec.chirp.f1_hz * spec.duration_s) + 1;
  const std::uint64_t figure_points =
      std::min<std::uint64_t>(n, static_cast<std::uint64_t>(RodMediaTrace::kFigurePoints));
  std::uint64_t kept = bins * 48 + (spec.excitation == RodExcitation::kChirp ? cycles * sizeof(LoopCycle) : 0) +
                       static_cast<std::uint64_t>(frames) * 24 + (figures ? figure_points * 48 : 0);
  constexpr std::uint64_t kBase = 64ull << 20;  // the process, models, FFTW plans, renderer
  const std::uint64_t cases = spec.cases.size();
  return kBase + static_cast<std::uint64_t>(running) * n * per_sample + cases * kept;
}

namespace {

// The models of every case: for the simulation without meshes; with meshes for the video and snapshot
// (read now, so that a mesh that cannot be read is refused before anything runs).
struct RodModels {
  std::map<double, std::shared_ptr<const physics::RobotModel>> simulated, drawn;
  std::vector<std::shared_ptr<const physics::RobotModel>> drawn_per_case;
};

RodModels load_models(const RodSpec& spec, bool draws_scene) {
  RodModels m;
  for (const RodCase& c : spec.cases) {
    if (!m.simulated.count(c.tip_mass_kg)) m.simulated[c.tip_mass_kg] = load_rod_model(spec, c.tip_mass_kg);
    if (draws_scene && !m.drawn.count(c.tip_mass_kg)) m.drawn[c.tip_mass_kg] = load_rod_model(spec, c.tip_mass_kg, true);
    if (draws_scene) m.drawn_per_case.push_back(m.drawn[c.tip_mass_kg]);
  }
  return m;
}

// Refuses up front what cannot fit: the FRF's transform length is an int, and the machine's memory.
void check_run_fits(RunContext& ctx, const RodSpec& spec, int running, bool figures, std::size_t frames) {
  const std::int64_t steps = rod_steps(spec);
  if (spec.excitation == RodExcitation::kChirp && steps > std::numeric_limits<int>::max()) {
    ctx.config.fail("sim.duration_s", "at most 2^31 - 1 samples for the FRF (sim.duration_s / sim.dt_s = " +
                                          std::to_string(steps) + ")");
  }
  // Tables kept in memory (RunOptions::records): every case's timeseries rows, 15 numbers each.
  const std::uint64_t kept_rows = ctx.options.records != nullptr && spec.write_timeseries
                                      ? static_cast<std::uint64_t>((steps + spec.decimate - 1) / spec.decimate)
                                      : 0;
  const std::uint64_t records_bytes = spec.cases.size() * kept_rows * rod_sample_channels().size() * sizeof(double);
  check_memory(ctx.config.source(),
               rod_memory_bytes(spec, running, figures, static_cast<std::int64_t>(frames)) + records_bytes,
               available_memory_bytes(), spec.cases.size(), spec.duration_s,
               "shorten sim.duration_s, lower --jobs or run fewer cases");
}

// PD "match" case i takes b from its target's FRF (the match_to controller at the first tip mass).
void match_damping(RodSpec& spec, std::size_t i, const std::vector<RodCaseResult>& results) {
  RodCase& c = spec.cases[i];
  const double first_mass = spec.cases.front().tip_mass_kg;
  size_t target = spec.cases.size();
  for (size_t j = 0; j < spec.cases.size(); ++j) {
    if (spec.cases[j].controller == c.match_to && spec.cases[j].tip_mass_kg == first_mass) target = j;
  }
  if (target == spec.cases.size() || !results[target].frf) throw std::logic_error("PD match target missing");
  const double J1 = results[target].inertia_kgm2;
  c.law.pd.b_Nms_per_rad =
      match_pd_damping(*results[target].frf, c.law.pd.k_Nm_per_rad, J1, spec.fit_f_lo_hz, spec.fit_f_hi_hz);
}

}  // namespace

void run_rod_experiment(RunContext& ctx) {
  RodSpec spec = read_rod_spec(ctx.config);
  const MediaSpec media = read_media_spec(ctx.config, rod_keys(), rod_media_defaults());
  ctx.config.check_unknown_keys();

  // Fixed laws first; PD "match" cases then take b from their target's FRF at the first tip mass.
  // Cases are independent (own World, own seed, own result slot), so they may run on several threads.
  std::vector<size_t> fixed, matched;
  for (size_t i = 0; i < spec.cases.size(); ++i) (spec.cases[i].match_pd_damping ? matched : fixed).push_back(i);
  const bool figures = ctx.out && ctx.options.figures;
  RodRecording rec;
  rec.frame_ticks = media_frame_ticks(media, ctx, spec.dt_s, spec.duration_s, rod_steps(spec) - 1);
  const int running = std::max(worker_count(ctx.options.jobs, fixed.size()), worker_count(ctx.options.jobs, matched.size()));
  check_run_fits(ctx, spec, running, figures, rec.frame_ticks.size());
  const bool draws_scene = (ctx.out && ctx.options.video) || ctx.options.snapshot_time_s.has_value();
  RodModels models = load_models(spec, draws_scene);
  ctx.input_checked();

  std::vector<RodCaseResult> results(spec.cases.size());
  RunRecords* records = ctx.options.records;
  if (records != nullptr) {
    records->cases.assign(spec.cases.size(), {});
    for (size_t i = 0; i < spec.cases.size(); ++i) records->cases[i].name = spec.cases[i].name;
  }
  std::atomic<size_t> done{0};
  auto simulate = [&](size_t i) {
    RodCase& c = spec.cases[i];
    ctx.progress.update(static_cast<double>(done++) / spec.cases.size(), "case " + c.name);
    RodCaseResult& r = results[i];
    RodRecording case_rec;
    case_rec.figure = figures;
    case_rec.chirp_figure = figures && i == 0 && spec.excitation != RodExcitation::kNone;
    case_rec.frame_ticks = rec.frame_ticks;
    std::unique_ptr<RowStream> csv;
    if (ctx.out && spec.write_timeseries) csv = open_timeseries_stream(*ctx.out, c.name, rod_sample_channels(), spec.timeseries_format);
    case_rec.timeseries = csv.get();
    if (records != nullptr && spec.write_timeseries) case_rec.memory = &records->cases[i].tables["timeseries"];
    RodSignals sig = simulate_rod_case(spec, c, models.simulated[c.tip_mass_kg], ctx.seed * 1000 + i, case_rec, r);
    if (csv) csv->close();
    analyse_rod_case(spec, c, sig, r, ctx.out);
    if (ctx.out) write_rod_frf_files(c, r, *ctx.out);
    if (records != nullptr) keep_rod_tables(r, records->cases[i]);
  };
  parallel_for(fixed, ctx.options.jobs, simulate);
  for (size_t i : matched) match_damping(spec, i, results);
  parallel_for(matched, ctx.options.jobs, simulate);
  ctx.progress.update(1.0, "analysis and outputs");
  write_rod_summary(spec, results, ctx.summary);
  write_rod_media(ctx, spec, media, results, models.drawn_per_case);
}

}  // namespace phd::exp
