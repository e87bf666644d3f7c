// The 1-DoF rod experiments (section III): chirp identification (Fig. 5), step and impulse responses,
// hardware-like conditions (Fig. 6). Cases are controllers x tip masses.
//
// Per tick (1 kHz), with q measured through the sensor model and optional filters:
//   dq  = q_des - q_meas,  dqd = qd_des - qd_meas
//   tau_ctrl   = law(dq, dqd)                          PD, PHD (eq. 10), hyperbola (eq. 7), Reid (eq. 8)
//   tau_gcomp  = -tau_g,predicted(q_meas)              tip mass known up to a relative error (eq. 11)
//   tau_applied = clamp(tau_ctrl + tau_gcomp + tau_chirp, +-torque_limit)
//   J qdd = tau_g(q) + tau_applied                     Bullet multibody, or the RK4 reference
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controllers/joint_impedance.h"
#include "controllers/signal_filters.h"
#include "experiments/analysis.h"
#include "experiments/config.h"
#include "experiments/csv_stream.h"
#include "experiments/experiment.h"
#include "experiments/signals.h"
#include "physics/robot_model.h"

namespace phd::exp {

struct RodCase {
  std::string name;                 // e.g. "phd_m0.66kg"
  std::string controller;           // the controller table's name in the file
  ctrl::JointImpedance law;
  double tip_mass_kg = 0.66;
  bool match_pd_damping = false;    // PD b tuned to the FRF of `match_to` at the first tip mass
  std::string match_to;
};

struct RodSpec {
  // [sim]
  double dt_s = 1e-3;
  double duration_s = 60.0;
  double gravity_mps2 = 9.81;
  std::string engine = "bullet";    // "bullet" or "rk4" (reference integrator)
  // [robot]
  std::string urdf_path;
  std::string tip_link = "tip";
  // [reference]
  std::string reference = "constant";  // "constant" or "step"
  double q_des_rad = 0.0;
  double step_rad = 0.1;
  double step_time_s = 0.5;
  // [excitation]
  std::string excitation = "chirp";    // "chirp", "impulse" or "none"
  Chirp chirp;
  Pulse pulse;                          // torque impulse [N m s]
  // [gravity_compensation]
  bool gravity_compensation = true;
  double gcomp_mass_error = 0.0;        // relative error of the predicted tip mass
  // [sensor], [filter], [actuator]
  ctrl::SensorParams q_sensor, qd_sensor;
  double q_quantum_rad = 0.0;
  bool filter_velocity = false, filter_torque = false;
  ctrl::LowPassParams filter;
  double torque_limit_Nm = 0.0;         // 0: unlimited
  // [analysis]
  double fit_f_lo_hz = 0.1, fit_f_hi_hz = 4.0;
  double loop_band = 0.15;              // cycles within +-15 % of the resonance enter zeta_loop
  std::vector<double> loop_frequencies_hz{0.2, 4.0};  // extra single loops written (Fig. 6 d, f)
  // [output]
  bool write_timeseries = true;
  int decimate = 1;

  std::vector<RodCase> cases;
};

// Reads every rod key of the experiment file (and fails on any it does not know).
RodSpec read_rod_spec(Config& config);

// The number of simulated samples (ticks) of a case: duration / dt, in 64 bits (dt 1e-6 s over 3000 s is
// 3e9, beyond int).
std::int64_t rod_steps(const RodSpec& spec);
// The time of sample i [s]: i / rate when the rate is a whole number of hertz (the nearest double to the
// true time, which prints short), else i dt. The same for every case and engine.
double rod_sample_time(const RodSpec& spec, std::int64_t i);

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

// What simulate_rod_case records besides the signals and the summary figures.
struct RodRecording {
  CsvStream* timeseries = nullptr;         // timeseries.csv rows (every spec.decimate-th), or none
  bool figure = false;                    // the timeseries figure's series
  bool chirp_figure = false;              // ... and the excitation torque's
  std::vector<std::int64_t> frame_ticks;  // sorted, unique ticks whose state frames show
};

// Simulates one case. model: the rod with its tip mass set. Fills r.inertia_kgm2, r.steps, the maxima
// and r.media; returns the signals the analysis needs. Throws SimulationError on divergence.
RodSignals simulate_rod_case(const RodSpec& spec, const RodCase& c, std::shared_ptr<const physics::RobotModel> model,
                             std::uint64_t seed, const RodRecording& rec, RodCaseResult& r);

// The rod model with the given tip mass [kg]; meshes are read only when it is drawn.
std::shared_ptr<const physics::RobotModel> load_rod_model(const RodSpec& spec, double tip_mass_kg,
                                                          bool load_meshes = false);

// Peak memory a rod run needs [bytes] (an estimate): per case running at once (`running`) its full-rate
// signals and the FRF's transforms, per case what it keeps (FRF bins, cycles, figure series, frames).
std::uint64_t rod_memory_bytes(const RodSpec& spec, int running, bool figures, std::int64_t frames);

void run_rod_experiment(RunContext& ctx);

}  // namespace phd::exp
