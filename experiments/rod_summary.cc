// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/rod_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "physics/errors.h"

namespace phd::exp {

std::size_t RodMediaTrace::frame_at(double t_s, double dt_s) const {
  if (steps <= 0 || frame_ticks.empty()) return 0;
  const std::int64_t k = std::clamp<std::int64_t>(std::llround(t_s / dt_s), 0, steps - 1);
  const auto it = std::lower_bound(frame_ticks.begin(), frame_ticks.end(), k);
  return static_cast<std::size_t>(std::min<std::ptrdiff_t>(it - frame_ticks.begin(), frame_ticks.size() - 1));
}

// A figure series of n samples, fed one at a time: every sample while n <= kFigurePoints, else per bin
// of ceil(n / (kFigurePoints / 4)) samples the first, the lowest, the highest (first of equals) and the
// last, in sample order, each once.
class RodRecorder::FigureSeries {
 public:
  FigureSeries(std::int64_t n, std::vector<double>& x, std::vector<double>& y) : x_(x), y_(y) {
    constexpr std::int64_t bins = RodMediaTrace::kFigurePoints / 4;
    bin_ = n <= RodMediaTrace::kFigurePoints ? 1 : (n + bins - 1) / bins;
    x_.reserve(static_cast<std::size_t>(std::min(n, RodMediaTrace::kFigurePoints)));
    y_.reserve(x_.capacity());
  }
  void add(double x, double y) {
    if (bin_ == 1) {
      x_.push_back(x);
      y_.push_back(y);
      return;
    }
    if (count_ == 0) {
      first_ = lo_ = hi_ = {x, y, 0};
    } else {
      if (y < lo_.y) lo_ = {x, y, count_};
      if (y > hi_.y) hi_ = {x, y, count_};
    }
    last_ = {x, y, count_};
    if (++count_ == bin_) finish();
  }
  void finish() {
    if (count_ == 0) return;
    emit(first_);
    const Point& a = lo_.k < hi_.k ? lo_ : hi_;
    const Point& b = lo_.k < hi_.k ? hi_ : lo_;
    if (a.k != first_.k) emit(a);
    if (b.k != a.k && b.k != last_.k) emit(b);
    if (last_.k != first_.k && last_.k != a.k) emit(last_);
    count_ = 0;
  }

 private:
  struct Point {
    double x = 0.0, y = 0.0;
    std::int64_t k = 0;  // index in the bin
  };
  void emit(const Point& p) {
    x_.push_back(p.x);
    y_.push_back(p.y);
  }
  std::vector<double>& x_;
  std::vector<double>& y_;
  std::int64_t bin_ = 1, count_ = 0;
  Point first_, lo_, hi_, last_;
};

RodRecorder::RodRecorder(const RodSpec& spec, const RodCaseSim& sim, const RodRecording& rec, RodCaseResult& r)
    : spec_(spec), rec_(rec), r_(r) {
  const std::int64_t n = sim.steps();
  r.inertia_kgm2 = sim.inertia_kgm2();
  r.steps = n;
  r.media.steps = n;
  if (spec.excitation == RodExcitation::kChirp) {
    sig_.dq_rad.resize(static_cast<std::size_t>(n));
    sig_.tau_controller_Nm.resize(static_cast<std::size_t>(n));
  }
  if (spec.reference == RodReference::kStep || spec.excitation == RodExcitation::kImpulse) {
    sig_.q_rad.resize(static_cast<std::size_t>(n));
  }
  if (rec.figure) {
    fig_q_ = std::make_unique<FigureSeries>(n, r.media.q_t_s, r.media.q_rad);
    fig_tau_ = std::make_unique<FigureSeries>(n, r.media.tau_t_s, r.media.tau_controller_Nm);
    if (rec.chirp_figure) fig_chirp_ = std::make_unique<FigureSeries>(n, r.media.chirp_t_s, r.media.tau_chirp_Nm);
  }
  if (rec.memory != nullptr) {
    rec.memory->names = rod_sample_channels();
    rec.memory->columns.assign(rec.memory->names.size(), {});
    for (auto& col : rec.memory->columns) col.reserve(static_cast<std::size_t>((n + spec.decimate - 1) / spec.decimate));
  }
  r.media.frame_ticks = rec.frame_ticks;
  r.media.frame_q_rad.reserve(rec.frame_ticks.size());
  r.media.frame_tau_chirp_Nm.reserve(rec.frame_ticks.size());
}

RodRecorder::~RodRecorder() = default;

// timeseries.csv rows as they are produced, the analysis signals, the summary maxima, the figure
// series and the frame states.
void RodRecorder::add(const RodSample& s) {
  const std::int64_t i = i_++;
  if (rec_.timeseries != nullptr && i % spec_.decimate == 0) rec_.timeseries->row(s.values().data());
  if (rec_.memory != nullptr && i % spec_.decimate == 0) {
    const std::array<double, 15> v = s.values();
    for (std::size_t c = 0; c < v.size(); ++c) rec_.memory->columns[c].push_back(v[c]);
  }
  if (!sig_.dq_rad.empty()) {
    sig_.dq_rad[i] = s.dq_rad;
    sig_.tau_controller_Nm[i] = s.tau_controller_Nm;
  }
  if (!sig_.q_rad.empty()) sig_.q_rad[i] = s.q_rad;
  r_.max_abs_displacement_rad = std::max(r_.max_abs_displacement_rad, std::abs(s.q_rad - spec_.q_des_rad));
  r_.max_abs_torque_Nm = std::max(r_.max_abs_torque_Nm, std::abs(s.tau_applied_Nm));
  if (fig_q_) {
    fig_q_->add(s.t_s, s.q_rad);
    fig_tau_->add(s.t_s, s.tau_controller_Nm);
    if (fig_chirp_) fig_chirp_->add(s.t_s, s.tau_ext_Nm);
  }
  while (next_frame_ < rec_.frame_ticks.size() && rec_.frame_ticks[next_frame_] == i) {
    r_.media.frame_q_rad.push_back(s.q_rad);
    r_.media.frame_tau_chirp_Nm.push_back(s.tau_ext_Nm);
    ++next_frame_;
  }
}

RodSignals RodRecorder::finish() {
  if (fig_q_) {
    fig_q_->finish();
    fig_tau_->finish();
    if (fig_chirp_) fig_chirp_->finish();
  }
  return std::move(sig_);
}

RodSignals simulate_rod_case(const RodSpec& spec, const RodCase& c, std::shared_ptr<const physics::RobotModel> model,
                             std::uint64_t seed, const RodRecording& rec, RodCaseResult& r) {
  RodCaseSim sim(spec, c, std::move(model), seed);
  RodRecorder recorder(spec, sim, rec, r);
  while (!sim.done()) {
    recorder.add(sim.step());
    if (((sim.tick() - 1) & 4095) == 0) throw_if_interrupted();
  }
  return recorder.finish();
}

namespace {

nlohmann::json law_json(const ctrl::JointImpedance& law) {
  nlohmann::json j;
  j["type"] = ctrl::to_string(law.type);
  switch (law.type) {
    case ctrl::ImpedanceType::Pd:
      j["k_Nm_per_rad"] = law.pd.k_Nm_per_rad;
      j["b_Nms_per_rad"] = law.pd.b_Nms_per_rad;
      break;
    case ctrl::ImpedanceType::Phd:
      j["k_Nm_per_rad"] = law.phd.k_Nm_per_rad;
      j["beta"] = law.phd.beta;
      j["n_Nm"] = law.phd.n_Nm;
      j["d_rad_s"] = law.phd.d_rad_s;
      break;
    case ctrl::ImpedanceType::Hyperbola:
      j["k_Nm_per_rad"] = law.hyperbola.k_Nm_per_rad;
      j["beta"] = law.hyperbola.beta;
      j["lambda_Nm2"] = law.hyperbola.lambda_Nm2;
      break;
    case ctrl::ImpedanceType::Reid:
      j["k_Nm_per_rad"] = law.reid.k_Nm_per_rad;
      j["eta"] = law.reid.eta;
      break;
  }
  return j;
}

double json_number(double v) { return std::isfinite(v) ? v : 0.0; }

// The single loop nearest each requested frequency (and the resonance), for Fig. 6 d-f: fills r.loops
// and r.loops_json from the case's signals; writes loops.csv.
void select_loops(const RodSpec& spec, const RodSignals& sig, double f_res, RodCaseResult& r, OutputDir* out,
                  const RodCase& c) {
  if (r.cycles.empty()) return;
  std::vector<std::pair<std::string, double>> wanted;
  for (double f : spec.loop_frequencies_hz) wanted.emplace_back(f < f_res ? "low" : "high", f);
  wanted.emplace_back("resonance", f_res);
  std::sort(wanted.begin(), wanted.end(), [](auto& a, auto& b) { return a.second < b.second; });
  std::vector<double> band_index, band_f, t, dq, tau;
  for (size_t w = 0; w < wanted.size(); ++w) {
    const auto& [label, f] = wanted[w];
    const LoopCycle* best = &r.cycles.front();
    for (const LoopCycle& cy : r.cycles) {
      if (std::abs(std::log(cy.f_hz / f)) < std::abs(std::log(best->f_hz / f))) best = &cy;
    }
    RodLoop loop;
    loop.band = label;
    loop.wanted_hz = f;
    loop.cycle = *best;
    double mean_tau = 0.0;
    for (std::int64_t i = best->begin; i < best->end; ++i) {
      mean_tau += sig.tau_controller_Nm[i];
      loop.t_s.push_back(rod_sample_time(spec, i));
      loop.dq_rad.push_back(sig.dq_rad[i]);
      loop.tau_controller_Nm.push_back(sig.tau_controller_Nm[i]);
    }
    mean_tau /= static_cast<double>(std::max<std::int64_t>(1, best->end - best->begin));
    // zeta per loop: ~0 for a near-linear loop, beta/pi for a hysteretic one; mean torque: the bias.
    r.loops_json.push_back({{"band", label}, {"index", w}, {"f_hz", best->f_hz}, {"energy_J", best->energy_J},
                            {"amplitude_rad", best->amplitude_rad}, {"zeta", best->zeta}, {"mean_torque_Nm", mean_tau}});
    band_index.insert(band_index.end(), loop.t_s.size(), static_cast<double>(w));
    band_f.insert(band_f.end(), loop.t_s.size(), best->f_hz);
    t.insert(t.end(), loop.t_s.begin(), loop.t_s.end());
    dq.insert(dq.end(), loop.dq_rad.begin(), loop.dq_rad.end());
    tau.insert(tau.end(), loop.tau_controller_Nm.begin(), loop.tau_controller_Nm.end());
    r.loops.push_back(std::move(loop));
  }
  CsvTable csv;  // band: index into summary "loops" (sorted by frequency: low, resonance, high)
  csv.add("band", band_index);
  csv.add("f_hz", band_f);
  csv.add("t_s", t);
  csv.add("dq_rad", dq);
  csv.add("tau_controller_Nm", tau);
  if (out) out->write_text(c.name + "/loops.csv", csv.to_string());
}

// The model's natural frequency sqrt(k / J) / (2 pi) [Hz] of a case.
double model_natural_frequency_hz(const RodCase& c, const RodCaseResult& r) {
  return std::sqrt(c.law.stiffness_Nm_per_rad() / r.inertia_kgm2) / (2.0 * M_PI);
}

// When a chirp case's damping ratios cannot be trusted, why, in words a user can act on:
// - zeta_frf needs FRF bins inside the resonance: its half-power band is 2 zeta f_n wide (the model's
//   zeta and f_n) and the FRF's bins 1 / T apart. With fewer than kMinBandBins bins across the band the
//   fit overestimates light damping (the threshold's measurements: README, "summary.json");
// - zeta_loop needs a few loops near the resonance to average over;
// - the eq. 13 fit itself may miss the FRF (rms of the log error above 1: |H| off by a factor e).
std::vector<std::string> rod_case_warnings(const RodSpec& spec, const RodCase& c, const RodCaseResult& r) {
  std::vector<std::string> w;
  if (!r.fit || !r.frf) return w;
  char buf[320];
  const double zeta = c.law.nominal_zeta(r.inertia_kgm2);
  const double fn_hz = model_natural_frequency_hz(c, r);
  constexpr double kMinBandBins = 1.5;
  const double band_hz = 2.0 * zeta * fn_hz, bins = band_hz / r.frf->resolution_hz;
  if (std::isfinite(bins) && bins > 0.0 && bins < kMinBandBins) {
    std::snprintf(buf, sizeof buf,
                  "zeta_frf: the resonance's half-power band 2 zeta f_n = %.3g Hz (model) spans %.2g FRF bins of "
                  "%.3g Hz; below %.2g the fit overestimates light damping: sim.duration_s = %.3g s or more would "
                  "give %.2g",
                  band_hz, bins, r.frf->resolution_hz, kMinBandBins, spec.duration_s * kMinBandBins / bins, kMinBandBins);
    w.push_back(buf);
  }
  if (r.loop_cycles_used < 3) {
    std::snprintf(buf, sizeof buf, "zeta_loop: from %d loop%s near the resonance (3 or more make it steady)",
                  r.loop_cycles_used, r.loop_cycles_used == 1 ? "" : "s");
    w.push_back(buf);
  }
  if (r.fit->rms_log_error > 1.0) {
    std::snprintf(buf, sizeof buf, "fit: the eq. 13 model misses the FRF by an rms log error of %.3g (above 1)",
                  r.fit->rms_log_error);
    w.push_back(buf);
  }
  return w;
}

nlohmann::json case_json(const RodSpec& spec, const RodCase& c, const RodCaseResult& r) {
  nlohmann::json j;
  j["name"] = c.name;
  j["controller"] = c.controller;
  j["controller_type"] = ctrl::to_string(c.law.type);
  j["law"] = law_json(c.law);
  if (c.match_pd_damping) j["law"]["b_matched_to"] = c.match_to;
  j["tip_mass_kg"] = c.tip_mass_kg;
  j["inertia_kgm2"] = r.inertia_kgm2;
  j["nominal_zeta"] = c.law.nominal_zeta(r.inertia_kgm2);
  j["model_natural_frequency_hz"] = model_natural_frequency_hz(c, r);
  j["max_abs_displacement_rad"] = r.max_abs_displacement_rad;
  j["max_abs_torque_Nm"] = r.max_abs_torque_Nm;
  if (r.fit) {
    const ComplexStiffnessFit& f = *r.fit;
    j["zeta_frf"] = f.zeta();
    j["zeta_loop"] = json_number(r.zeta_loop);
    j["loop_cycles_used"] = r.loop_cycles_used;
    j["fit"] = {{"k", f.k},
                {"J", f.J},
                {"b", f.b},
                {"h", f.h},
                {"units", "k, h: N m/rad; J: kg m^2; b: N m s/rad"},
                {"zeta_msd", f.zeta_msd()},
                {"zeta_hysteretic", f.zeta_hysteretic()},
                {"natural_frequency_hz", f.natural_frequency_hz()},
                {"rms_log_error", f.rms_log_error},
                {"bins", f.bins},
                {"band_hz", {spec.fit_f_lo_hz, spec.fit_f_hi_hz}}};
    j["frf"] = {{"band_hz", {r.frf->f_lo_hz, r.frf->f_hi_hz}},
                {"resolution_hz", r.frf->resolution_hz},
                {"bins", r.frf->f_hz.size()}};
    j["loops"] = r.loops_json;
    if (const std::vector<std::string> w = rod_case_warnings(spec, c, r); !w.empty()) j["warnings"] = w;
  }
  if (r.step) {
    const StepMetrics& m = *r.step;
    j["step"] = {{"overshoot_pct", m.overshoot_pct},
                 {"rise_time_s", json_number(m.rise_time_s)},
                 {"settling_time_s", json_number(m.settling_time_s)},
                 {"peak_time_s", m.peak_time_s},
                 {"final_error_rad", m.final_error}};
  }
  if (r.impulse) {
    const ImpulseMetrics& m = *r.impulse;
    j["impulse"] = {{"peak_rad", m.peak},
                    {"peak_time_s", m.peak_time_s},
                    {"overshoot", m.overshoot},
                    {"settling_time_s", m.settling_time_s}};
  }
  return j;
}

}  // namespace

Frf rod_chirp_frf(const RodSpec& spec, RodSignals& sig) {
  // The FRF of the displacement q_meas - q_des = -dq (an exact negation in IEEE arithmetic, so dq's
  // storage serves both) over the chirp torque (recomputed: a function of t alone).
  const Chirp& chirp = spec.chirp;
  std::vector<double> tau_chirp(sig.dq_rad.size());
  for (size_t k = 0; k < tau_chirp.size(); ++k) tau_chirp[k] = chirp.value(rod_sample_time(spec, static_cast<std::int64_t>(k)));
  for (double& v : sig.dq_rad) v = -v;
  Frf frf = compute_frf(tau_chirp, sig.dq_rad, spec.dt_s, chirp.f0_hz, chirp.f1_hz);
  for (double& v : sig.dq_rad) v = -v;
  return frf;
}

// The analysis of one case right after its simulation, while its signals are alive: FRF, eq. 13 fit,
// cycles, eq. 14 zeta, the single loops; step or impulse metrics.
void analyse_rod_case(const RodSpec& spec, const RodCase& c, RodSignals& sig, RodCaseResult& r, OutputDir* out) {
  if (spec.excitation == RodExcitation::kChirp) {
    const Chirp& chirp = spec.chirp;
    r.frf = rod_chirp_frf(spec, sig);
    r.fit = fit_complex_stiffness(*r.frf, spec.fit_f_lo_hz, spec.fit_f_hi_hz);
    r.cycles = chirp_cycles(chirp, spec.dt_s, sig.dq_rad, sig.tau_controller_Nm, c.law.stiffness_Nm_per_rad());
    // Eq. 14 on the loops the rod really made near its natural frequency (its own cycles, not the
    // chirp's: a lightly damped rod keeps ringing at f_n while the sweep moves on).
    double peak = 0.0;
    for (double v : sig.dq_rad) peak = std::max(peak, std::abs(v));
    const std::vector<LoopCycle> own = response_cycles(spec.dt_s, sig.dq_rad, sig.tau_controller_Nm,
                                                       c.law.stiffness_Nm_per_rad(), 0.05 * peak);
    r.zeta_loop = loop_zeta(own, r.fit->natural_frequency_hz(), spec.loop_band, 0.5, &r.loop_cycles_used);
    select_loops(spec, sig, r.fit->natural_frequency_hz(), r, out, c);
  }
  if (spec.reference == RodReference::kStep) {
    r.step = step_metrics(sig.q_rad, spec.dt_s, spec.step_time_s, spec.q_des_rad, spec.q_des_rad + spec.step_rad);
  }
  if (spec.excitation == RodExcitation::kImpulse) {
    r.impulse = impulse_metrics(sig.q_rad, spec.dt_s, spec.pulse.start_s, spec.q_des_rad);
  }
}

void write_rod_frf_files(const RodCase& c, const RodCaseResult& r, OutputDir& out) {
  if (!r.frf) return;
  std::vector<double> f, mag, mag_db, phase, fit_mag, fit_phase;
  for (size_t i = 0; i < r.frf->f_hz.size(); ++i) {
    f.push_back(r.frf->f_hz[i]);
    mag.push_back(std::abs(r.frf->h[i]));
    mag_db.push_back(20.0 * std::log10(mag.back()));
    phase.push_back(std::arg(r.frf->h[i]) * 180.0 / M_PI);
    const std::complex<double> m = r.fit->model(f.back());
    fit_mag.push_back(std::abs(m));
    fit_phase.push_back(std::arg(m) * 180.0 / M_PI);
  }
  CsvTable csv;
  csv.add("f_hz", f);
  csv.add("mag_rad_per_Nm", mag);
  csv.add("mag_db", mag_db);
  csv.add("phase_deg", phase);
  csv.add("fit_mag_rad_per_Nm", fit_mag);
  csv.add("fit_phase_deg", fit_phase);
  out.write_text(c.name + "/frf.csv", csv.to_string());

  std::vector<double> cf, ce, ca, cz;
  for (const LoopCycle& cy : r.cycles) {
    cf.push_back(cy.f_hz);
    ce.push_back(cy.energy_J);
    ca.push_back(cy.amplitude_rad);
    cz.push_back(cy.zeta);
  }
  CsvTable cyc;
  cyc.add("f_hz", cf);
  cyc.add("energy_J", ce);
  cyc.add("amplitude_rad", ca);
  cyc.add("zeta", cz);
  out.write_text(c.name + "/cycles.csv", cyc.to_string());
}

void keep_rod_tables(const RodCaseResult& r, CaseRecords& out) {
  if (!r.frf) return;
  RecordTable& frf = out.tables["frf"];
  frf.names = {"f_hz", "h_re_rad_per_Nm", "h_im_rad_per_Nm", "fit_re_rad_per_Nm", "fit_im_rad_per_Nm"};
  frf.columns.assign(frf.names.size(), {});
  for (std::size_t i = 0; i < r.frf->f_hz.size(); ++i) {
    const std::complex<double> m = r.fit->model(r.frf->f_hz[i]);
    frf.columns[0].push_back(r.frf->f_hz[i]);
    frf.columns[1].push_back(r.frf->h[i].real());
    frf.columns[2].push_back(r.frf->h[i].imag());
    frf.columns[3].push_back(m.real());
    frf.columns[4].push_back(m.imag());
  }
  RecordTable& cyc = out.tables["cycles"];
  cyc.names = {"f_hz", "energy_J", "amplitude_rad", "zeta"};
  cyc.columns.assign(cyc.names.size(), {});
  for (const LoopCycle& cy : r.cycles) {
    cyc.columns[0].push_back(cy.f_hz);
    cyc.columns[1].push_back(cy.energy_J);
    cyc.columns[2].push_back(cy.amplitude_rad);
    cyc.columns[3].push_back(cy.zeta);
  }
  RecordTable& loops = out.tables["loops"];
  loops.names = {"band", "f_hz", "t_s", "dq_rad", "tau_controller_Nm"};
  loops.columns.assign(loops.names.size(), {});
  for (std::size_t w = 0; w < r.loops.size(); ++w) {
    const RodLoop& l = r.loops[w];
    loops.columns[0].insert(loops.columns[0].end(), l.t_s.size(), static_cast<double>(w));
    loops.columns[1].insert(loops.columns[1].end(), l.t_s.size(), l.cycle.f_hz);
    loops.columns[2].insert(loops.columns[2].end(), l.t_s.begin(), l.t_s.end());
    loops.columns[3].insert(loops.columns[3].end(), l.dq_rad.begin(), l.dq_rad.end());
    loops.columns[4].insert(loops.columns[4].end(), l.tau_controller_Nm.begin(), l.tau_controller_Nm.end());
  }
}

void write_rod_summary(const RodSpec& spec, const std::vector<RodCaseResult>& results, nlohmann::json& summary) {
  const double first_mass = spec.cases.front().tip_mass_kg;
  nlohmann::json cases = nlohmann::json::array();
  for (size_t i = 0; i < spec.cases.size(); ++i) cases.push_back(case_json(spec, spec.cases[i], results[i]));
  summary["cases"] = cases;

  // Inertia sensitivity per controller: zeta at the last tip mass over zeta at the first.
  if (spec.excitation == RodExcitation::kChirp) {
    nlohmann::json cmp = nlohmann::json::object();
    for (size_t i = 0; i < spec.cases.size(); ++i) {
      for (size_t j = i + 1; j < spec.cases.size(); ++j) {
        const RodCase &a = spec.cases[i], &b = spec.cases[j];
        if (a.controller != b.controller || a.tip_mass_kg != first_mass) continue;
        const double J1 = results[i].inertia_kgm2, J2 = results[j].inertia_kgm2;
        cmp[a.controller] = {{"tip_masses_kg", {a.tip_mass_kg, b.tip_mass_kg}},
                             {"zeta_frf_ratio", results[j].fit->zeta() / results[i].fit->zeta()},
                             {"zeta_loop_ratio", json_number(results[j].zeta_loop / results[i].zeta_loop)},
                             {"sqrt_J1_over_J2", std::sqrt(J1 / J2)}};
      }
    }
    summary["inertia_sensitivity"] = cmp;
  }
}

}  // namespace phd::exp
