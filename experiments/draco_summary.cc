// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/draco_summary.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace phd::exp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Energy of one closed window [b, e) of tau over x (trapezoid, stored spring energy removed), as
// LoopCycle (the formula of analysis.cc's cycles).
LoopCycle window_cycle(const std::vector<double>& x, const std::vector<double>& tau, double k, std::int64_t b,
                       std::int64_t e, double f) {
  LoopCycle c;
  c.begin = b;
  c.end = e;
  c.f_hz = f;
  double en = 0.0, sum = 0.0, sum2 = 0.0;
  for (std::int64_t i = b; i + 1 < e; ++i) {
    en += 0.5 * (tau[i] + tau[i + 1]) * (x[i + 1] - x[i]);
    sum += x[i];
    sum2 += x[i] * x[i];
  }
  en -= 0.5 * k * (x[e - 1] * x[e - 1] - x[b] * x[b]);
  c.energy_J = en;
  const double count = static_cast<double>(e - 1 - b), mean = sum / count;
  c.amplitude_rad = std::sqrt(2.0 * std::max(0.0, sum2 / count - mean * mean));
  c.zeta = c.amplitude_rad > 0.0 ? en / (2.0 * M_PI * k * c.amplitude_rad * c.amplitude_rad) : 0.0;
  return c;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

double json_number(double v) { return std::isfinite(v) ? v : 0.0; }

nlohmann::json leg_json(const LegValues& v) { return v.empty() ? nlohmann::json(nullptr) : nlohmann::json(v); }

nlohmann::json controller_json(const DracoController& k) {
  nlohmann::json j;
  j["per_leg_joint"] = kDracoLegJoints;
  j["acceleration"] = {{"type", to_string(k.acceleration)}, {"k_per_s2", leg_json(k.acc_k_per_s2)}};
  if (k.acceleration == AccelerationLaw::kPd) {
    j["acceleration"]["kd_per_s"] = leg_json(k.acc_b_per_s);
  } else {
    j["acceleration"]["beta"] = leg_json(k.acc_beta);
    j["acceleration"]["n_radps2"] = leg_json(k.acc_n_radps2);
    j["acceleration"]["d_radps"] = leg_json(k.acc_d_radps);
  }
  j["low_level"] = {{"type", to_string(k.low_level)}, {"k_Nm_per_rad", leg_json(k.ll_k_Nm_per_rad)}};
  if (k.low_level == LowLevelLaw::kPd) {
    j["low_level"]["b_Nms_per_rad"] = leg_json(k.ll_b_Nms_per_rad);
  } else if (k.low_level == LowLevelLaw::kPhd) {
    j["low_level"]["beta"] = leg_json(k.ll_beta);
    j["low_level"]["n_Nm"] = leg_json(k.ll_n_Nm);
    j["low_level"]["d_radps"] = leg_json(k.ll_d_radps);
  } else {
    j["low_level"]["zeta"] = k.ll_zeta;
  }
  if (!k.match_to.empty()) {
    j["pd_damping_matched_to"] = k.match_to;
    j["pd_damping_match_by"] = to_string(k.match_by);
    j["pd_damping_scale"] = k.damping_scale;  // the dampings listed are the inertia match; times this scale
  }
  return j;
}

nlohmann::json balance_json(const DracoSpec& spec, const CaseResult& r) {
  const bool ok = !r.fell && r.max_torso_height_error_m <= spec.balance_height_m &&
                  r.max_foot_slip_m <= spec.balance_slip_m && r.max_foot_tilt_deg <= spec.balance_tilt_deg &&
                  r.qp_failures == 0;
  return {{"max_torso_height_error_m", r.max_torso_height_error_m},
          {"max_com_error_m", r.max_com_error_m},
          {"max_foot_slip_m", r.max_foot_slip_m},
          {"max_foot_tilt_deg", r.max_foot_tilt_deg},
          {"max_torso_tilt_deg", r.max_torso_tilt_deg},
          {"max_abs_torque_Nm", r.max_abs_tau_Nm},
          {"qp_failures", r.qp_failures},
          {"damping_matrix_failures", r.damping_failures},
          {"torso_height_target_m", r.torso_z0},
          {"com_height_target_m", r.com_z_target},
          {"criteria", {{"height_m", spec.balance_height_m}, {"slip_m", spec.balance_slip_m},
                        {"foot_tilt_deg", spec.balance_tilt_deg}}},
          {"ok", ok}};
}

nlohmann::json qp_json(const CaseResult& r) {
  const double max = r.solve_time_us.empty() ? 0.0 : *std::max_element(r.solve_time_us.begin(), r.solve_time_us.end());
  return {{"failures", r.qp_failures},
          {"solve_time_wall_clock_us", {{"median", median(r.solve_time_us)}, {"max", max}}},
          {"note", "solve times are wall-clock diagnostics: they differ from run to run"}};
}

// Impulse metrics of the hip pitch and knee (Fig. 7) into j, and the figure's curves: from 0.2 s before
// the impulse to 2 s after, q - q_ref (or q - q(t0)).
void impulse_json(const DracoSpec& spec, const CaseResult& r, const CaseResult* ref, const AnalysisJoints& aj,
                  nlohmann::json& j, DracoCurves& cv) {
  const std::int64_t i0 = std::llround(spec.impulse_time_s / spec.dt_s);
  nlohmann::json imp = nlohmann::json::object();
  for (const auto& [name, d] : {std::pair{aj.hip_name, aj.hip_dof}, std::pair{aj.knee_name, aj.knee_dof}}) {
    if (i0 >= r.steps) break;
    double slope = 0.0;
    const ImpulseMetrics m = impulse_of(spec, r, d, &slope, ref);
    imp[name] = {{"baseline_rad", r.q[d][i0]},
                 {"baseline", ref == nullptr ? "q(t0) + drift fitted before the impulse" : "run without the impulse"},
                 {"baseline_drift_radps", slope},
                 {"peak_rad", m.peak},
                 {"peak_time_s", m.peak_time_s},
                 {"overshoot", m.overshoot},
                 {"settling_time_s", m.settling_time_s}};
  }
  j["impulse"] = imp;
  const std::int64_t b = std::max<std::int64_t>(0, i0 - std::llround(0.2 / spec.dt_s));
  const std::int64_t e = std::min<std::int64_t>(ref ? std::min(r.steps, ref->steps) : r.steps, i0 + std::llround(2.0 / spec.dt_s));
  const int h = aj.hip_dof, k = aj.knee_dof;
  for (std::int64_t i = b; i < e; ++i) {
    cv.t_s.push_back(static_cast<double>(i - i0) * spec.dt_s);
    cv.hip_rad.push_back(ref ? r.q[h][i] - ref->q[h][i] : r.q[h][i] - r.q[h][i0]);
    cv.knee_rad.push_back(ref ? r.q[k][i] - ref->q[k][i] : r.q[k][i] - r.q[k][i0]);
  }
  if (i0 < r.steps) {
    j["overshoot_hip_pitch"] = imp[aj.hip_name]["overshoot"];
    j["overshoot_knee"] = imp[aj.knee_name]["overshoot"];
  }
}

// Loops of the low level (Fig. 8): one window per push period after the skipped cycles; the last full
// cycle of each joint for the plot (and loops.csv).
nlohmann::json loops_json(const DracoSpec& spec, const DracoController& ctrl_spec, const CaseResult& r,
                          const AnalysisJoints& aj, const std::vector<int>& slot, DracoCurves& cv,
                          const OutputDir* out, const std::string& case_name) {
  nlohmann::json loops = nlohmann::json::object();
  const std::int64_t per = std::llround(1.0 / (spec.push_frequency_hz * spec.dt_s));
  const std::int64_t first = std::llround(spec.push_start_s / spec.dt_s) + spec.push_skip_cycles * per;
  const std::int64_t last_b = r.steps >= first + per ? first + ((r.steps - first) / per - 1) * per : -1;
  std::vector<double> lt;
  std::vector<std::vector<double>> ldq(aj.loop_dofs.size()), ltau(aj.loop_dofs.size());
  for (size_t a = 0; a < aj.loop_dofs.size(); ++a) {
    const int d = aj.loop_dofs[a];
    const double k = ctrl_spec.ll_k_Nm_per_rad[slot[d]];
    double e_sum = 0.0, amp_sum = 0.0, z_sum = 0.0, bias_sum = 0.0;
    int cycles = 0;
    for (std::int64_t b = first; b + per <= r.steps; b += per) {
      const LoopCycle cy = window_cycle(r.dq[d], r.tau_ll[d], k, b, b + per + 1 <= r.steps ? b + per + 1 : b + per,
                                        spec.push_frequency_hz);
      e_sum += cy.energy_J;
      amp_sum += cy.amplitude_rad;
      z_sum += cy.zeta;
      double bias = 0.0;
      for (std::int64_t i = b; i < b + per; ++i) bias += r.tau_ll[d][i];
      bias_sum += bias / static_cast<double>(per);
      ++cycles;
    }
    loops[aj.loop_names[a]] = {{"cycles", cycles},
                               {"energy_per_cycle_J", cycles ? e_sum / cycles : 0.0},
                               {"amplitude_rad", cycles ? amp_sum / cycles : 0.0},
                               {"zeta_loop", cycles ? json_number(z_sum / cycles) : 0.0},
                               {"mean_torque_Nm", cycles ? bias_sum / cycles : 0.0}};
    for (std::int64_t i = last_b; last_b >= 0 && i < last_b + per; ++i) {
      if (a == 0) lt.push_back(static_cast<double>(i) * spec.dt_s);
      ldq[a].push_back(r.dq[d][i]);
      ltau[a].push_back(r.tau_ll[d][i]);
    }
  }
  cv.loop_dq_rad = ldq;
  cv.loop_tau_Nm = ltau;
  if (out && !lt.empty()) {
    CsvTable csv;
    csv.add("t_s", lt);
    for (size_t a = 0; a < aj.loop_dofs.size(); ++a) {
      csv.add(aj.loop_names[a] + "_dq_rad", ldq[a]);
      csv.add(aj.loop_names[a] + "_tau_ll_Nm", ltau[a]);
    }
    out->write_csv(case_name + "/loops.csv", csv);
  }
  return loops;
}

}  // namespace

DracoNeeds::DracoNeeds(const DracoSpec& spec, const AnalysisJoints& aj, int n) : q(n, false), loop(n, false) {
  if (spec.disturbance == DracoDisturbance::kTorsoPitchImpulse) q[aj.hip_dof] = q[aj.knee_dof] = true;
  if (spec.disturbance == DracoDisturbance::kSinePush) {
    for (int d : aj.loop_dofs) loop[d] = true;
  }
}

DracoRecorder::DracoRecorder(const DracoSpec& spec, DracoCaseSim& sim, const DracoNeeds& needs,
                             const OutputDir* csv_out, const std::vector<std::int64_t>* pose_ticks, RecordTable* memory)
    : needs_(needs), decimate_(spec.decimate), poses_(pose_ticks != nullptr), memory_(memory) {
  const int n = sim.nominal().num_dofs;
  const std::int64_t steps = sim.steps();
  r_.torso_z0 = sim.torso_z0_m();
  r_.com_z_target = sim.com_z_target_m();
  r_.q.assign(n, std::vector<double>());
  r_.dq.assign(n, std::vector<double>());
  r_.tau_ll.assign(n, std::vector<double>());
  for (int d = 0; d < n; ++d) {
    if (needs.q[d]) r_.q[d].resize(static_cast<std::size_t>(steps));
    if (needs.loop[d]) r_.dq[d].resize(static_cast<std::size_t>(steps));
    if (needs.loop[d]) r_.tau_ll[d].resize(static_cast<std::size_t>(steps));
  }
  r_.solve_time_us.reserve(static_cast<std::size_t>(steps));
  r_.poses.dt_s = spec.dt_s;
  if (pose_ticks) r_.poses.start(*pose_ticks, n);
  if (csv_out || memory_) {
    const std::vector<std::string> columns = draco_columns(sim.nominal(), sim.state());
    if (csv_out) csv_ = open_timeseries_stream(*csv_out, sim.case_spec().name, columns, spec.timeseries_format);
    if (memory_) {
      memory_->names = columns;
      memory_->columns.assign(columns.size(), {});
      for (auto& col : memory_->columns) col.reserve(static_cast<std::size_t>((steps + decimate_ - 1) / decimate_));
    }
    row_.resize(columns.size());
    sim.read_contacts_every(decimate_);
  }
}

void DracoRecorder::add(const DracoTick& tk) {
  const ctrl::FloatingBaseState& st = *tk.state;
  const ctrl::WbcOutput& out = *tk.out;
  const std::int64_t i = tk.i;
  if (poses_) r_.poses.push(i, st.world_from_base, st.q_joints, tk.com_true_m, tk.push_N);  // true COM
  r_.max_abs_tau_Nm = std::max(r_.max_abs_tau_Nm, out.tau_act_Nm.cwiseAbs().maxCoeff());
  r_.qp_failures = out.qp_failures_total;
  if (out.damping_failed) ++r_.damping_failures;
  r_.solve_time_us.push_back(out.qp_solve_time_s * 1e6);
  r_.max_torso_height_error_m = std::max(r_.max_torso_height_error_m, std::abs(tk.torso_z_m - r_.torso_z0));
  r_.max_com_error_m = std::max(r_.max_com_error_m, (st.com_world_m - *tk.com_target_m).norm());
  r_.max_torso_tilt_deg = std::max(r_.max_torso_tilt_deg, tk.torso_tilt_deg);
  r_.max_foot_slip_m = std::max(r_.max_foot_slip_m, tk.slip_m);
  r_.max_foot_tilt_deg = std::max({r_.max_foot_tilt_deg, tk.foot_tilt_deg[0], tk.foot_tilt_deg[1]});
  for (std::size_t d = 0; d < needs_.q.size(); ++d) {
    if (needs_.q[d]) r_.q[d][i] = st.q_joints[d];
    if (needs_.loop[d]) {
      r_.dq[d][i] = out.q_des_rad[d] - st.q_joints[d];
      r_.tau_ll[d][i] = out.tau_ll_spring_Nm[d] + out.tau_ll_damping_Nm[d];
    }
  }
  if ((csv_ || memory_) && i % decimate_ == 0) {
    draco_row(tk, row_.data());
    if (csv_) csv_->row(row_.data());
    if (memory_) {
      for (std::size_t k = 0; k < row_.size(); ++k) memory_->columns[k].push_back(row_[k]);
    }
  }
}

CaseResult DracoRecorder::finish(const DracoCaseSim& sim) {
  const std::int64_t i = sim.ticks();
  r_.fell = sim.fell();
  r_.fall_time_s = sim.fall_time_s();
  r_.fall_reason = sim.fall_reason();
  r_.steps = i;
  r_.simulated_s = static_cast<double>(i) * sim.dt_s();
  for (auto* signals : {&r_.q, &r_.dq, &r_.tau_ll}) {
    for (auto& v : *signals) {
      if (!v.empty()) v.resize(static_cast<std::size_t>(i));
    }
  }
  if (poses_) r_.poses.finish(i);
  if (csv_) csv_->close();
  return std::move(r_);
}

CaseResult simulate_case(const DracoSpec& spec, const DracoCase& dc, std::shared_ptr<const physics::RobotModel> plant,
                         std::shared_ptr<const physics::RobotModel> nominal, const DracoNeeds& needs, Progress& progress,
                         std::string_view progress_phase, double progress_lo, double progress_hi, const OutputDir* csv_out,
                         const std::vector<std::int64_t>* pose_ticks, RecordTable* memory) {
  DracoCaseSim sim(spec, dc, std::move(plant), std::move(nominal));
  DracoRecorder recorder(spec, sim, needs, csv_out, pose_ticks, memory);
  const double steps = static_cast<double>(sim.steps());
  while (!sim.done()) {
    const DracoTick& tick = sim.step();
    recorder.add(tick);
    if (!tick.fell && (tick.i & 1023) == 0) {
      throw_if_interrupted();
      progress.update_share(progress_phase, progress_lo, progress_hi, static_cast<double>(tick.i) / steps, "case " + dc.name);
    }
  }
  return recorder.finish(sim);
}

ImpulseMetrics impulse_of(const DracoSpec& spec, const CaseResult& r, int d, double* slope_out, const CaseResult* ref) {
  const std::int64_t i0 = std::llround(spec.impulse_time_s / spec.dt_s);
  if (i0 >= r.steps) return {};
  if (ref != nullptr) {
    std::vector<double> y(r.q[d].begin(), r.q[d].end());
    const std::int64_t m = std::min(r.steps, ref->steps);
    y.resize(static_cast<std::size_t>(m));
    for (std::int64_t i = i0; i < m; ++i) y[i] = r.q[d][i] - ref->q[d][i] + r.q[d][i0];
    if (slope_out) *slope_out = 0.0;
    return impulse_metrics(y, spec.dt_s, spec.impulse_time_s, r.q[d][i0]);
  }
  const std::int64_t w = std::min<std::int64_t>(i0, std::llround(spec.impulse_detrend_s / spec.dt_s));
  double slope = 0.0;
  if (w >= 2) {
    double st = 0.0, sy = 0.0, stt = 0.0, sty = 0.0;
    for (std::int64_t i = i0 - w; i <= i0; ++i) {
      const double t = static_cast<double>(i - i0) * spec.dt_s, y = r.q[d][i];
      st += t;
      sy += y;
      stt += t * t;
      sty += t * y;
    }
    const double n = static_cast<double>(w + 1);
    slope = (n * sty - st * sy) / (n * stt - st * st);
  }
  std::vector<double> y(r.q[d].begin(), r.q[d].end());
  for (std::int64_t i = i0; i < r.steps; ++i) y[i] -= slope * static_cast<double>(i - i0) * spec.dt_s;
  if (slope_out) *slope_out = slope;
  return impulse_metrics(y, spec.dt_s, spec.impulse_time_s, r.q[d][i0]);
}

void tune_overshoot_matches(DracoSpec& spec, const std::function<const CaseResult&(int)>& target_result,
                            const DracoPlants& plants, std::shared_ptr<const physics::RobotModel> nominal,
                            const DracoNeeds& needs, int hip_dof, Progress& progress) {
  const int nc = static_cast<int>(spec.cases.size());
  constexpr int kIterations = 9;  // bisection steps on log(damping scale)
  std::vector<int> matched;        // the cases searched, for the progress line's shares
  for (int ci = 0; ci < nc; ++ci) {
    const DracoController& k = spec.controller_of(spec.cases[ci]);
    if (k.match_by == MatchBy::kImpulseOvershoot && spec.cases[ci].payload_kg == spec.payloads_kg.front()) matched.push_back(ci);
  }
  const double searches = static_cast<double>(matched.size());
  for (std::size_t m = 0; m < matched.size(); ++m) {
    const int ci = matched[m];
    DracoController& k = spec.controller_of(spec.cases[ci]);
    int target = -1;
    for (int cj = 0; cj < nc; ++cj) {
      if (spec.cases[cj].controller == k.match_to && spec.cases[cj].payload_kg == spec.payloads_kg.front()) target = cj;
    }
    if (target < 0) throw std::logic_error("draco: match target missing");
    const double want = impulse_of(spec, target_result(target), hip_dof).overshoot;
    DracoSpec short_spec = spec;  // the search only needs the response to the impulse
    short_spec.duration_s = std::min(spec.duration_s, spec.impulse_time_s + 2.0);
    double lo = std::log(0.02), hi = std::log(5.0);  // overshoot falls as the damping scale grows
    for (int it = 0; it < kIterations; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double share_lo = (static_cast<double>(m) + static_cast<double>(it) / kIterations) / searches;
      const CaseResult tr = simulate_case(short_spec, with_damping_scale(spec.cases[ci], std::exp(mid)),
                                          plants.at(spec.cases[ci].payload_kg), nominal, needs, progress,
                                          "matching the impulse overshoot", share_lo, share_lo + 1.0 / (kIterations * searches),
                                          nullptr);
      const double got = tr.fell ? kInf : impulse_of(short_spec, tr, hip_dof).overshoot;
      (got > want ? lo : hi) = mid;
    }
    k.damping_scale = std::exp(0.5 * (lo + hi));
  }
}

nlohmann::json case_summary(const DracoSpec& spec, int ci, const CaseResult& r, const CaseResult* ref,
                            const AnalysisJoints& aj, const physics::RobotModel& nominal, DracoCurves& cv,
                            const OutputDir* out) {
  const DracoCase& dc = spec.cases[ci];
  const DracoController& k = spec.controller_of(dc);
  cv.label = dc.name;
  cv.dashed = dc.payload_kg != spec.payloads_kg.front();
  cv.rgba = draco_case_rgba(spec, ci);  // lighter per payload, as in the GUI (and dashed: cv.dashed)
  nlohmann::json j;
  j["name"] = dc.name;
  j["controller"] = dc.controller;
  j["acceleration_law"] = to_string(k.acceleration);
  j["low_level_law"] = to_string(k.low_level);
  j["law"] = controller_json(k);
  j["payload_kg"] = dc.payload_kg;
  j["payload_link"] = spec.payload_link;
  j["payload_known_to_controller"] = false;
  j["control_model"] = physics::to_string(spec.control_model);
  j["fell"] = r.fell;
  j["fall_time_s"] = r.fell ? nlohmann::json(r.fall_time_s) : nlohmann::json(nullptr);
  j["fall_reason"] = r.fall_reason;
  j["simulated_s"] = r.simulated_s;
  j["balance"] = balance_json(spec, r);
  j["qp"] = qp_json(r);
  j["overshoot_hip_pitch"] = nullptr;
  j["overshoot_knee"] = nullptr;
  if (spec.disturbance == DracoDisturbance::kTorsoPitchImpulse) impulse_json(spec, r, ref, aj, j, cv);
  nlohmann::json loops = nlohmann::json::object();
  if (spec.disturbance == DracoDisturbance::kSinePush) {
    loops = loops_json(spec, k, r, aj, leg_slot_of_dof(nominal, spec.layout), cv, out, dc.name);
  }
  j["loops"] = loops;
  nlohmann::json energy = nlohmann::json::object();
  for (auto it = loops.begin(); it != loops.end(); ++it) energy[it.key()] = it.value()["energy_per_cycle_J"];
  j["loop_energy_J"] = energy;
  return j;
}

nlohmann::json overshoot_by_payload(const DracoSpec& spec, const nlohmann::json& cases) {
  nlohmann::json cmp = nlohmann::json::array();
  for (double m : spec.payloads_kg) {
    nlohmann::json row = {{"payload_kg", m}};
    for (const auto& c : cases) {
      if (c["payload_kg"].get<double>() != m) continue;
      row[c["controller"].get<std::string>()] = {{"overshoot_hip_pitch", c["overshoot_hip_pitch"]},
                                                 {"overshoot_knee", c["overshoot_knee"]},
                                                 {"fell", c["fell"]}};
    }
    cmp.push_back(row);
  }
  return cmp;
}

std::uint64_t draco_memory_bytes(const DracoSpec& spec, const DracoNeeds& needs, std::size_t frames, int dofs) {
  const std::uint64_t steps = static_cast<std::uint64_t>(std::max<std::int64_t>(0, std::llround(spec.duration_s / spec.dt_s)));
  const std::uint64_t per_case = steps * (8 + 8 * static_cast<std::uint64_t>(needs.q_dofs()) +
                                          16 * static_cast<std::uint64_t>(needs.loop_dofs())) +
                                 frames * (sizeof(Eigen::Isometry3d) + 8 * static_cast<std::uint64_t>(dofs) + 32);
  const bool refs = spec.disturbance == DracoDisturbance::kTorsoPitchImpulse && spec.impulse_reference;
  const std::uint64_t per_ref = refs ? steps * (8 + 8 * static_cast<std::uint64_t>(needs.q_dofs())) : 0;
  constexpr std::uint64_t kBase = 256ull << 20;  // the process, models (MuJoCo, DART), worlds, renderer
  return kBase + spec.cases.size() * (per_case + per_ref);
}

}  // namespace phd::exp
