// SPDX-License-Identifier: BSD-3-Clause
// What a rod run records and reports: the recorder fed one RodSample per tick (timeseries.csv rows,
// the analysis signals, the summary maxima, the figure series and the frame states), the analysis of a
// case (FRF, eq. 13 fit, cycles, eq. 14 zeta, single loops; step or impulse metrics), the per-case CSV
// files and summary.json's "cases" and "inertia_sensitivity".
#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "experiments/analysis.h"
#include "experiments/row_stream.h"
#include "experiments/output.h"
#include "experiments/rod_session.h"
#include "experiments/rod_spec.h"

namespace phd::exp {

// What the figures, the video and the snapshot need of one case, in a bounded form.
struct RodMediaTrace {
  std::int64_t steps = 0;  // samples simulated
  // Timeseries figure series (x: time [s]): every sample while a case has at most kFigurePoints, else the
  // first, lowest, highest and last sample of each of kFigurePoints / 4 equal bins (the shape drawn per
  // pixel column is the same). Empty when no figure is drawn; the chirp torque only for the first case.
  static constexpr std::int64_t kFigurePoints = 65536;
  std::vector<double> q_t_s, q_rad, tau_t_s, tau_controller_Nm, chirp_t_s, tau_chirp_Nm;
  // Frames: q and the excitation torque at the ticks frames show (sorted, unique). Empty unless a video
  // or a snapshot is drawn.
  std::vector<std::int64_t> frame_ticks;
  std::vector<double> frame_q_rad, frame_tau_chirp_Nm;
  // The recorded tick nearest t_s (clamped to the run), as an index into frame_ticks; 0 when none.
  std::size_t frame_at(double t_s, double dt_s) const;
};

// The single loop nearest a wanted frequency (loops.csv, summary "loops", Fig. 6 d-f).
struct RodLoop {
  std::string band;                // "low", "resonance" or "high"
  double wanted_hz = 0.0;          // the frequency asked for (the fitted natural frequency for "resonance")
  LoopCycle cycle;
  std::vector<double> t_s, dq_rad, tau_controller_Nm;  // [cycle samples]
};

// A simulated and analysed case: what is kept once its full-rate signals are dropped.
struct RodCaseResult {
  double inertia_kgm2 = 0.0;                  // J about the joint, from the model
  std::int64_t steps = 0;
  double max_abs_displacement_rad = 0.0;      // max |q - q_des_rad|
  double max_abs_torque_Nm = 0.0;             // max |tau_applied|
  std::optional<Frf> frf;                     // chirp runs
  std::optional<ComplexStiffnessFit> fit;     // chirp runs
  std::vector<LoopCycle> cycles;              // chirp cycles (one per 2 pi of chirp phase)
  double zeta_loop = std::numeric_limits<double>::quiet_NaN();
  int loop_cycles_used = 0;
  std::vector<RodLoop> loops;                 // chirp runs: sorted by frequency
  nlohmann::json loops_json = nlohmann::json::array();  // summary "loops"
  std::optional<StepMetrics> step;            // reference.type = "step"
  std::optional<ImpulseMetrics> impulse;      // excitation.type = "impulse"
  RodMediaTrace media;
};

// The full-rate signals the analysis of a case needs, [steps] each; alive only while it is analysed.
struct RodSignals {
  std::vector<double> dq_rad, tau_controller_Nm;  // chirp runs (dq = q_des - q_meas)
  std::vector<double> q_rad;                      // step and impulse runs
};

// What the recorder keeps besides the signals and the summary maxima.
struct RodRecording {
  RowStream* timeseries = nullptr;         // timeseries.{csv,npy} rows (every spec.decimate-th), or none
  RecordTable* memory = nullptr;          // the same rows kept in memory (RunOptions::records), or none
  bool figure = false;                    // the timeseries figure's series
  bool chirp_figure = false;              // ... and the excitation torque's
  std::vector<std::int64_t> frame_ticks;  // sorted, unique ticks whose state frames show
};

// Fed every sample of one case in tick order: `while (!sim.done()) recorder.add(sim.step())`. Fills
// r.inertia_kgm2, r.steps, the maxima and r.media; finish() returns the signals the analysis needs.
class RodRecorder {
 public:
  RodRecorder(const RodSpec& spec, const RodCaseSim& sim, const RodRecording& rec, RodCaseResult& r);
  ~RodRecorder();
  void add(const RodSample& s);
  RodSignals finish();

 private:
  class FigureSeries;
  const RodSpec& spec_;
  const RodRecording& rec_;
  RodCaseResult& r_;
  RodSignals sig_;
  std::int64_t i_ = 0;
  std::size_t next_frame_ = 0;
  std::unique_ptr<FigureSeries> fig_q_, fig_tau_, fig_chirp_;
};

// Simulates one case to the end through a recorder. model: the rod with its tip mass set. Throws
// SimulationError on divergence.
RodSignals simulate_rod_case(const RodSpec& spec, const RodCase& c, std::shared_ptr<const physics::RobotModel> model,
                             std::uint64_t seed, const RodRecording& rec, RodCaseResult& r);

// The FRF of the displacement q_meas - q_des over the chirp torque (chirp runs).
Frf rod_chirp_frf(const RodSpec& spec, RodSignals& sig);
// The analysis of one case right after its simulation, while its signals are alive; writes loops.csv
// when out is given.
void analyse_rod_case(const RodSpec& spec, const RodCase& c, RodSignals& sig, RodCaseResult& r, OutputDir* out);
// <case>/frf.csv and <case>/cycles.csv (chirp runs).
void write_rod_frf_files(const RodCase& c, const RodCaseResult& r, OutputDir& out);
// The case's FRF ("frf": f_hz, h_re_rad_per_Nm, h_im_rad_per_Nm, fit_re_rad_per_Nm, fit_im_rad_per_Nm),
// chirp cycles ("cycles": as cycles.csv) and single loops ("loops": as loops.csv) for RunOptions::records
// (chirp runs; nothing otherwise).
void keep_rod_tables(const RodCaseResult& r, CaseRecords& out);
// summary.json's "cases" (one object per case) and "inertia_sensitivity" (chirp runs), into summary.
void write_rod_summary(const RodSpec& spec, const std::vector<RodCaseResult>& results, nlohmann::json& summary);

}  // namespace phd::exp
