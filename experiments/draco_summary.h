// SPDX-License-Identifier: BSD-3-Clause
// What the DRACO batch runner makes of the cases' ticks: the recorder (metrics, timeseries.csv rows,
// the analysis signals, poses for video and snapshots), the impulse and loop analyses, the PD damping
// scale matched by impulse overshoot (Fig. 7 a-b), and the summary.json entries of each case.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiments/analysis.h"
#include "experiments/row_stream.h"
#include "experiments/draco_media.h"
#include "experiments/draco_session.h"
#include "experiments/experiment.h"
#include "experiments/draco_spec.h"
#include "experiments/output.h"

namespace phd::exp {

struct CaseResult {
  bool fell = false;
  double fall_time_s = 0.0;
  std::string fall_reason;
  double simulated_s = 0.0;
  std::int64_t steps = 0;
  // Full-rate signals for the analysis: [dof][steps], only for the DoFs it reads (see DracoNeeds); the
  // others stay empty. timeseries.csv is written while the case runs.
  std::vector<std::vector<double>> q, dq, tau_ll;
  // Balance.
  double max_torso_height_error_m = 0.0, max_com_error_m = 0.0, max_foot_slip_m = 0.0, max_foot_tilt_deg = 0.0,
         max_torso_tilt_deg = 0.0, max_abs_tau_Nm = 0.0;
  long qp_failures = 0;
  long damping_failures = 0;
  std::vector<double> solve_time_us;  // wall-clock, diagnostics only
  double torso_z0 = 0.0, com_z_target = 0.0;
  DracoPoseTrace poses;  // every tick, for video and snapshots (empty unless asked for)
};

// Which DoFs the analysis reads: q of the hip pitch and knee (torso_pitch_impulse), dq and tau_ll of the
// loop joints (sine_push).
struct DracoNeeds {
  std::vector<bool> q, loop;  // [dof]
  DracoNeeds(const DracoSpec& spec, const AnalysisJoints& aj, int n);
  int q_dofs() const { return static_cast<int>(std::count(q.begin(), q.end(), true)); }
  int loop_dofs() const { return static_cast<int>(std::count(loop.begin(), loop.end(), true)); }
};

// Fed one DracoTick per tick of one case: `while (!sim.done()) recorder.add(sim.step())`.
class DracoRecorder {
 public:
  // csv_out: timeseries.csv every spec.decimate ticks (null: none); pose_ticks: ticks frames show (null: none);
  // memory: the same rows kept in memory as columns (RunOptions::records; null: none).
  DracoRecorder(const DracoSpec& spec, DracoCaseSim& sim, const DracoNeeds& needs, const OutputDir* csv_out,
                const std::vector<std::int64_t>* pose_ticks, RecordTable* memory = nullptr);
  void add(const DracoTick& tick);
  CaseResult finish(const DracoCaseSim& sim);

 private:
  const DracoNeeds& needs_;
  int decimate_;
  bool poses_;
  CaseResult r_;
  std::unique_ptr<RowStream> csv_;
  RecordTable* memory_ = nullptr;
  std::vector<double> row_;
};

// One case run to its end (or its fall) through the recorder; its progress is the share [lo, hi) of the
// phase `progress_phase` (Progress::update_share).
CaseResult simulate_case(const DracoSpec& spec, const DracoCase& dc, std::shared_ptr<const physics::RobotModel> plant,
                         std::shared_ptr<const physics::RobotModel> nominal, const DracoNeeds& needs, Progress& progress,
                         std::string_view progress_phase, double progress_lo, double progress_hi, const OutputDir* csv_out,
                         const std::vector<std::int64_t>* pose_ticks = nullptr, RecordTable* memory = nullptr);

// impulse_metrics of joint d's q about a baseline (see draco_experiment.h): q - q_ref with a reference
// run, else q(t0) plus the drift fitted over disturbance.detrend_s before the impulse (its slope out).
ImpulseMetrics impulse_of(const DracoSpec& spec, const CaseResult& r, int d, double* slope_out = nullptr,
                          const CaseResult* ref = nullptr);

// PD "impulse_overshoot" matches: for each such controller, the damping scale s (bisected, 9 short runs,
// log scale in [0.02, 5]) giving its hip-pitch overshoot at the first payload the match_to controller's
// (target_result(case index): that case's full run); sets controllers' damping_scale.
void tune_overshoot_matches(DracoSpec& spec, const std::function<const CaseResult&(int)>& target_result,
                            const DracoPlants& plants, std::shared_ptr<const physics::RobotModel> nominal,
                            const DracoNeeds& needs, int hip_dof, Progress& progress);

// summary.json's entry of case ci and its figure curves; loops.csv of a sine push when out is given.
nlohmann::json case_summary(const DracoSpec& spec, int ci, const CaseResult& r, const CaseResult* ref,
                            const AnalysisJoints& aj, const physics::RobotModel& nominal, DracoCurves& curves,
                            const OutputDir* out);
// Fig. 7 comparison: overshoot of each controller, per payload.
nlohmann::json overshoot_by_payload(const DracoSpec& spec, const nlohmann::json& cases);

// Peak memory of a DRACO run [bytes] (an estimate): every case keeps its analysis signals and the QP
// solve times until the summary (the reference runs of an impulse too), plus the frame states.
std::uint64_t draco_memory_bytes(const DracoSpec& spec, const DracoNeeds& needs, std::size_t frames, int dofs);

}  // namespace phd::exp
