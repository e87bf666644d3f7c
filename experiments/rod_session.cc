// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/rod_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <stdexcept>

#include "experiments/media.h"
#include "experiments/output.h"
#include "experiments/rod_keys.h"
#include "experiments/rod_media.h"
#include "experiments/rod_summary.h"
#include "physics/errors.h"
#include "physics/kinematics.h"

namespace phd::exp {

std::array<double, 15> RodSample::values() const {
  return {t_s,           q_rad,          qd_rad_s,          q_meas_rad,   qd_meas_rad_s,
          q_des_rad,     dq_rad,         dqd_rad_s,         tau_spring_Nm, tau_damping_Nm,
          tau_controller_Nm, tau_gcomp_Nm, tau_gravity_Nm, tau_ext_Nm,   tau_applied_Nm};
}

const std::vector<std::string>& rod_sample_channels() {
  static const std::vector<std::string> names{
      "t_s",           "q_rad",          "qd_rad_s",          "q_meas_rad",   "qd_meas_rad_s",
      "q_des_rad",     "dq_rad",         "dqd_rad_s",         "tau_spring_Nm", "tau_damping_Nm",
      "tau_controller_Nm", "tau_gcomp_Nm", "tau_gravity_Nm", "tau_chirp_Nm", "tau_applied_Nm"};
  return names;
}

RodCaseSim::RodCaseSim(const RodSpec& spec, const RodCase& c, std::shared_ptr<const physics::RobotModel> model,
                       std::uint64_t seed)
    : spec_(spec), case_(c), model_(std::move(model)), seed_(seed), steps_(rod_steps(spec)) {
  spec_.cases.clear();  // a case needs only its own
  reset();
}

void RodCaseSim::reset() {
  tick_ = 0;
  sample_ = RodSample{};
  live_ = RodLiveInputs{};
  spring_.reset();
  spring_state_.reset();
  start_signal_chain();
  build_plant(spec_.q_des_rad, 0.0);
}

// Sensor models seeded per case; filters when switched on.
void RodCaseSim::start_signal_chain() {
  q_sensor_.emplace(spec_.q_sensor, seed_ * 2 + 0);
  qd_sensor_.emplace(spec_.qd_sensor, seed_ * 2 + 1);
  vel_filter_ = spec_.filter_velocity ? ctrl::SecondOrderLowPass(spec_.filter, spec_.dt_s) : ctrl::SecondOrderLowPass();
  tau_filter_ = spec_.filter_torque ? ctrl::SecondOrderLowPass(spec_.filter, spec_.dt_s) : ctrl::SecondOrderLowPass();
}

// Plant: Bullet, or the RK4 reference over the same equation of motion, at the given state.
void RodCaseSim::build_plant(double q_rad, double qd_rad_s) {
  const Eigen::Vector3d g(0.0, 0.0, -spec_.gravity_mps2);
  // J (J_eff with <mimic> followers) at the set point, where the case starts.
  truth_ = physics::single_dof_dynamics(*model_, Eigen::Isometry3d::Identity(), g, {}, spec_.q_des_rad);
  predicted_ = physics::single_dof_dynamics(*model_, Eigen::Isometry3d::Identity(), g,
                                            {{spec_.tip_link, 1.0 + spec_.gcomp_mass_error}}, spec_.q_des_rad);
  dof_ = physics::rod_dof(*model_);
  world_.reset();
  rk4_.reset();
  if (spec_.engine == RodEngine::kBullet) {
    physics::WorldOptions wo;
    wo.dt_s = spec_.dt_s;
    wo.gravity_mps2 = g;
    // <mimic> followers: one gear row each, coupled through the joint. The solver's sweeps converge
    // geometrically; 10 leave a velocity residual that holds a follower ~1e-8 rad off under load, 100
    // leave roundoff (a few rows: microseconds a step).
    if (model_->num_dofs > 1) wo.solver_iterations = 100;
    world_ = std::make_unique<physics::World>(wo);
    physics::BodyOptions bo;
    bo.fixed_base = true;
    bo.collisions = false;  // nothing to touch: the rig stands alone
    world_->add_body(model_, bo);
    physics::rod_dof_positions(*model_, q_rad, qv_);  // the followers where their <mimic> puts them
    physics::rod_dof_velocities(*model_, qd_rad_s, qdv_);
    tauv_.setZero(model_->num_dofs);
    world_->set_joint_state(0, qv_, qdv_);
  } else {
    rk4_ = std::make_unique<physics::Rk4SingleDof>(truth_);
    rk4_->q_rad = q_rad;
    rk4_->qd_rad_s = qd_rad_s;
  }
}

double RodCaseSim::q_rad() const {
  if (world_) return world_->joint_positions(0)[dof_];
  return rk4_->q_rad;
}

Eigen::VectorXd RodCaseSim::dof_positions_rad() const {
  Eigen::VectorXd q;
  if (world_) {
    world_->joint_positions(0, q);
  } else {
    physics::rod_dof_positions(*model_, rk4_->q_rad, q);
  }
  return q;
}

void RodCaseSim::check_state(double t_s, double q, double qd) const {
  if (!std::isfinite(q) || !std::isfinite(qd) || std::abs(qd) > 1e3) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "case '%s': simulation diverged at t = %.3f s, joint '%s': q = %g rad, qd = %g rad/s",
                  case_.name.c_str(), t_s, model_->joints[model_->dof_joints[dof_]].name.c_str(), q, qd);
    throw SimulationError(buf);
  }
}

const RodSample& RodCaseSim::step() {
  const std::int64_t i = tick_;
  const double t = rod_sample_time(spec_, i);
  double q, qd;
  if (world_) {
    world_->joint_positions(0, qv_);
    world_->joint_velocities(0, qdv_);
    q = qv_[dof_];
    qd = qdv_[dof_];
  } else {
    q = rk4_->q_rad;
    qd = rk4_->qd_rad_s;
  }
  check_state(t, q, qd);
  RodSample& s = sample_;
  s.t_s = t;
  s.q_rad = q;
  s.qd_rad_s = qd;
  s.q_meas_rad = q_sensor_->measure(q);
  s.qd_meas_rad_s = qd_sensor_->measure(qd);
  if (spec_.filter_velocity) s.qd_meas_rad_s = vel_filter_.step(s.qd_meas_rad_s);
  const bool stepped = spec_.reference == RodReference::kStep && t >= spec_.step_time_s;
  s.q_des_rad = stepped ? spec_.q_des_rad + spec_.step_rad : spec_.q_des_rad;
  if (live_.q_des_offset_rad() != 0.0) s.q_des_rad += live_.q_des_offset_rad();  // (no -0 turned into +0)
  s.dq_rad = s.q_des_rad - s.q_meas_rad;
  s.dqd_rad_s = -s.qd_meas_rad_s;
  if (custom_law_) {
    s.tau_spring_Nm = s.tau_damping_Nm = std::numeric_limits<double>::quiet_NaN();
    s.tau_controller_Nm = custom_law_(s.dq_rad, s.dqd_rad_s, t);
  } else {
    const ctrl::ImpedanceTorque law = case_.law.torque(s.dq_rad, s.dqd_rad_s);
    s.tau_spring_Nm = law.spring_Nm;
    s.tau_damping_Nm = law.damping_Nm;
    s.tau_controller_Nm = law.total_Nm();
  }
  if (spec_.filter_torque) s.tau_controller_Nm = tau_filter_.step(s.tau_controller_Nm);
  s.tau_gcomp_Nm = spec_.gravity_compensation ? -predicted_.gravity_torque_Nm(s.q_meas_rad) : 0.0;
  s.tau_gravity_Nm = truth_.gravity_torque_Nm(q);
  s.tau_ext_Nm = !live_.file_excitation()                      ? 0.0
                 : spec_.excitation == RodExcitation::kChirp     ? spec_.chirp.value(t)
                 : spec_.excitation == RodExcitation::kImpulse ? spec_.pulse.value(t)
                                                               : 0.0;
  if (const double live_Nm = live_.torque_Nm(t, spec_.dt_s); live_Nm != 0.0) s.tau_ext_Nm += live_Nm;
  if (spring_) s.tau_ext_Nm += spring_torque_Nm(q, qd);
  double tau = s.tau_controller_Nm + s.tau_gcomp_Nm + s.tau_ext_Nm;
  if (spec_.torque_limit_Nm > 0.0) tau = std::clamp(tau, -spec_.torque_limit_Nm, spec_.torque_limit_Nm);
  s.tau_applied_Nm = tau;
  if (world_) {
    tauv_[dof_] = tau;  // the followers are driven by their gears only
    world_->set_joint_torques(0, tauv_);
    world_->step();
  } else {
    rk4_->step(spec_.dt_s, tau);
  }
  ++tick_;
  return s;
}

void RodCaseSim::set_spec(const RodSpec& spec) {
  const bool sensors_changed = spec.q_sensor.noise_std != spec_.q_sensor.noise_std ||
                               spec.q_sensor.quantum != spec_.q_sensor.quantum ||
                               spec.qd_sensor.noise_std != spec_.qd_sensor.noise_std;
  const bool filter_changed = spec.filter.cutoff_rad_s != spec_.filter.cutoff_rad_s ||
                              spec.filter.damping != spec_.filter.damping;
  const bool vel_on = spec.filter_velocity && (!spec_.filter_velocity || filter_changed);
  const bool tau_on = spec.filter_torque && (!spec_.filter_torque || filter_changed);
  const bool gcomp_changed = spec.gcomp_mass_error != spec_.gcomp_mass_error;
  spec_ = spec;
  spec_.cases.clear();
  if (sensors_changed) {
    q_sensor_.emplace(spec_.q_sensor, seed_ * 2 + 0);
    qd_sensor_.emplace(spec_.qd_sensor, seed_ * 2 + 1);
  }
  if (vel_on) vel_filter_ = ctrl::SecondOrderLowPass(spec_.filter, spec_.dt_s);
  if (tau_on) tau_filter_ = ctrl::SecondOrderLowPass(spec_.filter, spec_.dt_s);
  if (gcomp_changed) {
    predicted_ = physics::single_dof_dynamics(*model_, Eigen::Isometry3d::Identity(),
                                              Eigen::Vector3d(0.0, 0.0, -spec_.gravity_mps2),
                                              {{spec_.tip_link, 1.0 + spec_.gcomp_mass_error}}, spec_.q_des_rad);
  }
}

void RodCaseSim::set_model(std::shared_ptr<const physics::RobotModel> model, double tip_mass_kg) {
  double q = spec_.q_des_rad, qd = 0.0;
  if (world_) {
    world_->joint_positions(0, qv_);
    world_->joint_velocities(0, qdv_);
    q = qv_[dof_];
    qd = qdv_[dof_];
  } else if (rk4_) {
    q = rk4_->q_rad;
    qd = rk4_->qd_rad_s;
  }
  model_ = std::move(model);
  case_.tip_mass_kg = tip_mass_kg;
  build_plant(q, qd);
}

void RodCaseSim::hold_spring(const std::optional<LinkSpring>& spring, const Eigen::Isometry3d& world_from_root) {
  if (!spring) {
    spring_.reset();
    spring_state_.reset();
    return;
  }
  const int link = model_->link_index(spring->link);
  if (link <= 0) throw InputError("case '" + case_.name + "': link '" + spring->link + "': expected a link the joint moves");
  if (!(std::isfinite(spring->stiffness_per_s2) && spring->stiffness_per_s2 > 0.0)) {
    throw InputError("case '" + case_.name + "': spring stiffness: expected a number > 0 (1/s^2)");
  }
  spring_ = spring;
  spring_link_ = link;
  spring_root_ = world_from_root;
}

// F = -k m_eff (x - x_target) - 2 sqrt(k) m_eff v at the picked point, as the joint torque dx/dq . F.
double RodCaseSim::spring_torque_Nm(double q_rad, double qd_rad_s) {
  Eigen::VectorXd qk;
  auto point_at = [&](double qq) {
    physics::rod_dof_positions(*model_, qq, qk);  // the followers move with it
    physics::forward_kinematics(*model_, spring_root_, qk, spring_poses_);
    return Eigen::Vector3d(spring_poses_[static_cast<std::size_t>(spring_link_)] * spring_->point_link_m);
  };
  constexpr double h_rad = 1e-6;
  const Eigen::Vector3d dx_dq = (point_at(q_rad + h_rad) - point_at(q_rad - h_rad)) / (2.0 * h_rad);
  const Eigen::Vector3d x = point_at(q_rad);
  const Eigen::Vector3d v = dx_dq * qd_rad_s;
  const double r2 = dx_dq.squaredNorm();
  const double m_eff_kg = r2 > 1e-12 ? truth_.inertia_kgm2 / r2 : 0.0;
  const double k = spring_->stiffness_per_s2;
  const Eigen::Vector3d f = -k * m_eff_kg * (x - spring_->target_world_m) - 2.0 * std::sqrt(k) * m_eff_kg * v;
  spring_state_ = LinkSpringState{.point_world_m = x, .target_world_m = spring_->target_world_m, .force_world_N = f};
  return dx_dq.dot(f);
}

void resolve_matched_damping(RodSpec& spec, std::uint64_t seed) {
  if (spec.cases.empty()) return;
  const double first_mass = spec.cases.front().tip_mass_kg;
  std::map<std::size_t, std::pair<Frf, double>> identified;  // target case: its FRF and J
  for (RodCase& c : spec.cases) {
    if (!c.match_pd_damping) continue;
    std::size_t target = spec.cases.size();
    for (std::size_t j = 0; j < spec.cases.size(); ++j) {
      if (spec.cases[j].controller == c.match_to && spec.cases[j].tip_mass_kg == first_mass) target = j;
    }
    if (target == spec.cases.size()) throw std::logic_error("PD match target missing");
    if (!identified.count(target)) {
      RodCaseResult r;
      RodSignals sig = simulate_rod_case(spec, spec.cases[target], load_rod_model(spec, first_mass), seed * 1000 + target,
                                         RodRecording{}, r);
      identified.emplace(target, std::make_pair(rod_chirp_frf(spec, sig), r.inertia_kgm2));
    }
    const auto& [frf, J1] = identified.at(target);
    c.law.pd.b_Nms_per_rad = match_pd_damping(frf, c.law.pd.k_Nm_per_rad, J1, spec.fit_f_lo_hz, spec.fit_f_hi_hz);
  }
}

namespace {

// Keys fixed while a session runs (they shape the cases, the plant or the clock); at t = 0 any key can change.
bool fixed_while_running(const std::string& key) {
  for (const char* prefix : {"sim.", "cases.", "output."}) {
    if (key.rfind(prefix, 0) == 0) return true;
  }
  if (key.rfind("robot.", 0) == 0) return key != "robot.tip_masses_kg";  // the model: URDF, joints, tip link
  return key == "seed" || key == "name" || key == "kind";
}

// Every case of a rod file stepped in lockstep; set() re-reads the file with the change through the
// same reader and hands the new parameters to each case at the next tick.
class RodSession final : public Session {
 public:
  RodSession(std::string path, std::vector<std::string> overrides)
      : path_(std::move(path)), overrides_(std::move(overrides)), loaded_(load(overrides_)), sims_(build(loaded_)),
        values_(sims_.size()) {
    clear_values();
  }

  const std::string& kind() const override { return kind_; }
  const KeyTable& keys() const override { return rod_keys(); }
  int num_cases() const override { return static_cast<int>(sims_.size()); }
  const std::string& case_name(int c) const override { return loaded_.spec.cases.at(static_cast<std::size_t>(c)).name; }
  Eigen::Vector4d case_rgba(int c) const override { return loaded_.rgba.at(static_cast<std::size_t>(c)); }
  double dt_s() const override { return loaded_.spec.dt_s; }
  std::int64_t total_ticks() const override { return rod_steps(loaded_.spec); }
  std::int64_t tick() const override { return tick_; }
  double time_s() const override { return tick_ == 0 ? 0.0 : sims_.front()->last().t_s; }

  void step(std::int64_t n) override {
    for (std::int64_t k = 0; k < n && !done(); ++k) {
      for (std::size_t c = 0; c < sims_.size(); ++c) values_[c] = sims_[c]->step().values();
      ++tick_;
    }
  }

  void reset() override {
    for (auto& sim : sims_) sim->reset();
    clear_values();
  }

  const std::vector<std::string>& channels() const override { return rod_sample_channels(); }
  std::span<const double> sample(int c) const override { return values_.at(static_cast<std::size_t>(c)); }

  void set(const std::string& key, const std::string& value) override {
    std::vector<std::string> next = overrides_;
    next.push_back(key + "=" + value);
    if (tick_ > 0 && fixed_while_running(key)) {
      throw InputError(path_ + ": key '" + key + "': cannot change while the session runs; reset() it first (at t = 0 "
                       "every key can change)");
    }
    Loaded l = load(next);  // the reader's checks and messages
    if (tick_ == 0) {
      sims_ = build(l);  // first: a case that fails to build leaves the session as it was
      for (std::size_t c = 0; c < custom_.size() && c < sims_.size(); ++c) sims_[c]->set_custom_law(custom_[c]);
      loaded_ = std::move(l);
      overrides_ = std::move(next);
      values_.assign(sims_.size(), {});
      clear_values();
      return;
    }
    apply_live(key, l);
    loaded_ = std::move(l);
    overrides_ = std::move(next);
  }

  std::string resolved_toml() const override { return loaded_.resolved_toml; }

  // The live tip masses folded into robot.tip_masses_kg (case i has mass index i % masses, read_cases'
  // order); a case's own law (set_rod_custom_law) is no key.
  std::string settings_toml(std::vector<std::string>* not_saved) const override {
    const std::vector<RodCase>& cases = loaded_.spec.cases;
    std::vector<std::string> file;
    for (const RodCase& c : cases) {
      if (c.controller == cases.front().controller) file.push_back(Config::format_number(c.tip_mass_kg));
    }
    std::vector<int> slot;
    std::vector<std::string> live;
    for (std::size_t i = 0; i < sims_.size(); ++i) {
      slot.push_back(static_cast<int>(i % file.size()));
      live.push_back(Config::format_number(sims_[i]->rod_case().tip_mass_kg));
    }
    std::vector<UnsavedCase> unsaved;
    const std::vector<std::string> masses = fold_case_values(file, slot, live, &unsaved);
    if (not_saved) {
      for (const UnsavedCase& u : unsaved) {
        const auto i = static_cast<std::size_t>(u.case_index);
        const std::string where = "robot.tip_masses_kg[" + std::to_string(i % file.size()) + "]";
        not_saved->push_back(case_name(u.case_index) + "'s tip mass " + live[i] + " kg: " +
                             (u.twice ? where + " cannot repeat another element's mass"
                                      : where + " is every controller's (move all its cases together)"));
      }
      for (std::size_t c = 0; c < custom_.size(); ++c) {
        if (custom_[c]) not_saved->push_back(case_name(static_cast<int>(c)) + "'s own law (set_rod_custom_law): no key says it");
      }
    }
    if (masses == file) return loaded_.resolved_toml;
    std::map<std::string, double> number;  // each text back to its value, without a parse
    for (std::size_t i = 0; i < sims_.size(); ++i) number[live[i]] = sims_[i]->rod_case().tip_mass_kg;
    for (const RodCase& c : cases) number[Config::format_number(c.tip_mass_kg)] = c.tip_mass_kg;
    std::vector<double> values;
    for (const std::string& m : masses) values.push_back(number.at(m));
    std::vector<std::string> next = overrides_;
    next.push_back("robot.tip_masses_kg=" + toml_float_list(values));
    return load(next).resolved_toml;
  }

  void set_custom_law(int c, RodCaseSim::CustomLaw law) {
    if (c < 0 || c >= num_cases()) {
      throw InputError(path_ + ": case " + std::to_string(c) + ": no such case (the session has " +
                       std::to_string(num_cases()) + ")");
    }
    custom_.resize(sims_.size());
    custom_[static_cast<std::size_t>(c)] = law;
    sims_[static_cast<std::size_t>(c)]->set_custom_law(std::move(law));
  }

  // ---- Live inputs, case parameters and the mouse spring (rod_live_inputs.h) ----

  std::span<const InputSpec> inputs() const override { return rod_inputs(); }

  void input(const std::string& name, const std::map<std::string, double>& given, int c) override {
    std::map<std::string, double> args = given;
    check_input(rod_inputs(), name, args);
    if (c < -1 || c >= num_cases()) {
      throw InputError("input '" + name + "': case " + std::to_string(c) + ": expected -1 (every case) or 0.." +
                       std::to_string(num_cases() - 1));
    }
    const std::size_t first = c < 0 ? 0 : static_cast<std::size_t>(c);
    const std::size_t last = c < 0 ? sims_.size() : first + 1;
    if (name == "tip_mass") {
      const double m = args.at("tip_mass_kg");
      for (std::size_t i = first; i < last; ++i) {
        if (sims_[i]->rod_case().tip_mass_kg != m) sims_[i]->set_model(plant_model(m), m);
      }
      return;
    }
    // Checked on a copy first, so a refused input changes no case.
    RodLiveInputs probe = sims_[first]->live_inputs();
    const double t_next_s = rod_sample_time(loaded_.spec, tick_);
    probe.start(name, args, t_next_s, loaded_.spec.dt_s);
    for (std::size_t i = first; i < last; ++i) sims_[i]->live_inputs().start(name, args, t_next_s, loaded_.spec.dt_s);
  }

  // k_Nm_per_rad, b_Nms_per_rad (PD), beta (PHD, hyperbola), J_kgm2, tip_mass_kg, zeta_model (the law's
  // nominal damping ratio on the case's present inertia: b/(2 sqrt(kJ)), beta/pi, eta/2).
  double case_parameter(int c, const std::string& name) const override {
    const RodCaseSim& sim = *sims_.at(static_cast<std::size_t>(c));
    const ctrl::JointImpedance& law = sim.rod_case().law;
    if (name == "k_Nm_per_rad") return law.stiffness_Nm_per_rad();
    if (name == "J_kgm2") return sim.inertia_kgm2();
    if (name == "tip_mass_kg") return sim.rod_case().tip_mass_kg;
    if (name == "zeta_model") return law.nominal_zeta(sim.inertia_kgm2());
    if (name == "b_Nms_per_rad" && law.type == ctrl::ImpedanceType::Pd) return law.pd.b_Nms_per_rad;
    if (name == "beta" && law.type == ctrl::ImpedanceType::Phd) return law.phd.beta;
    if (name == "beta" && law.type == ctrl::ImpedanceType::Hyperbola) return law.hyperbola.beta;
    return Session::case_parameter(c, name);
  }

  bool takes_link_springs() const override { return true; }
  void hold_link_spring(int c, const std::optional<LinkSpring>& spring) override {
    sims_.at(static_cast<std::size_t>(c))->hold_spring(spring, rig_pose(c));
  }
  std::optional<LinkSpringState> link_spring(int c) const override {
    return sims_.at(static_cast<std::size_t>(c))->spring_state();
  }

  std::optional<LinkPick> pick(const render::Ray& ray) const override {
    std::optional<LinkPick> best;
    for (int c = 0; c < num_cases(); ++c) {
      std::vector<Eigen::Isometry3d> poses;
      const physics::RobotModel& model = drawn_poses(c, poses);
      render::Scene s;
      render::add_robot(s, model, poses);
      std::erase_if(s.items, [](const render::DrawItem& it) { return it.link <= 0; });  // the base does not move
      const std::optional<render::RayHit> hit = render::ray_hit(s, ray);
      if (!hit || (best && hit->distance_m >= best->distance_m)) continue;
      const int link = s.items[hit->item].link;
      best = LinkPick{.case_index = c, .link = model.links[static_cast<std::size_t>(link)].name,
                      .point_world_m = hit->point_m,
                      .point_link_m = poses[static_cast<std::size_t>(link)].inverse() * hit->point_m,
                      .distance_m = hit->distance_m};
    }
    return best;
  }

  std::vector<std::pair<std::string, Eigen::Vector3d>> link_origins(int c) const override {
    std::vector<Eigen::Isometry3d> poses;
    const physics::RobotModel& model = drawn_poses(c, poses);
    std::vector<std::pair<std::string, Eigen::Vector3d>> out;
    for (std::size_t l = 1; l < model.links.size(); ++l) out.emplace_back(model.links[l].name, poses[l].translation());
    return out;
  }

  render::Scene scene() const override {
    std::vector<std::shared_ptr<const physics::RobotModel>> models;
    std::vector<double> q, tau;
    for (std::size_t c = 0; c < sims_.size(); ++c) {
      const double m = sims_[c]->rod_case().tip_mass_kg;
      if (!drawn_.count(m)) drawn_[m] = load_rod_model(loaded_.spec, m, true);
      models.push_back(drawn_[m]);
      q.push_back(tick_ == 0 ? sims_[c]->q_rad() : sims_[c]->last().q_rad);
      tau.push_back(tick_ == 0 ? 0.0 : sims_[c]->last().tau_ext_Nm);
    }
    RodSceneBuilder builder(loaded_.spec, loaded_.media, models);
    render::Scene scene;
    builder.build_state(q, tau, time_s(), scene);
    for (std::size_t c = 0; c < sims_.size(); ++c) add_spring_arrow(sims_[c]->spring_state(), scene);
    return scene;
  }

 private:
  struct Loaded {
    RodSpec spec;
    MediaSpec media;
    std::uint64_t seed = 0;
    std::string resolved_toml;
    std::vector<Eigen::Vector4d> rgba;  // [cases] their colours, fixed by the spec (the GUI asks every frame)
  };

  // The file with the overrides, read as `phdlab run` reads it; PD "match" damping identified.
  Loaded load(const std::vector<std::string>& overrides) const {
    const KeyTable& t = rod_keys();
    Config c = Config::load_file(path_, overrides);
    c.text(t, "name", {.def = std::filesystem::path(path_).stem().string()});
    c.text(t, "description");
    if (c.text(t, "kind") != "rod") c.fail("kind", "\"rod\" (this is a rod session)");
    Loaded l;
    l.seed = static_cast<std::uint64_t>(c.integer(t, "seed"));
    l.spec = read_rod_spec(c);
    l.media = read_media_spec(c, t, rod_media_defaults());
    c.check_unknown_keys();
    if (l.spec.excitation == RodExcitation::kChirp && rod_steps(l.spec) > std::numeric_limits<int>::max()) {
      c.fail("sim.duration_s", "at most 2^31 - 1 samples for the FRF (sim.duration_s / sim.dt_s = " +
                                   std::to_string(rod_steps(l.spec)) + ")");
    }
    l.resolved_toml = c.resolved_toml();
    for (std::size_t i = 0; i < l.spec.cases.size(); ++i) l.rgba.push_back(rod_case_rgba(l.spec, i));
    return l;
  }

  // Every case afresh at t = 0, seeded as the batch runner seeds it; l's PD "match" damping identified.
  static std::vector<std::unique_ptr<RodCaseSim>> build(Loaded& l) {
    resolve_matched_damping(l.spec, l.seed);
    std::vector<std::unique_ptr<RodCaseSim>> sims;
    std::map<double, std::shared_ptr<const physics::RobotModel>> models;
    for (std::size_t i = 0; i < l.spec.cases.size(); ++i) {
      const RodCase& c = l.spec.cases[i];
      if (!models.count(c.tip_mass_kg)) models[c.tip_mass_kg] = load_rod_model(l.spec, c.tip_mass_kg);
      sims.push_back(std::make_unique<RodCaseSim>(l.spec, c, models[c.tip_mass_kg], l.seed * 1000 + i));
    }
    return sims;
  }

  void clear_values() {
    tick_ = 0;
    for (std::size_t c = 0; c < sims_.size(); ++c) values_[c].fill(0.0);
  }

  // A change between two ticks: same cases; laws, masses and the other parameters handed to each case.
  void apply_live(const std::string& key, Loaded& l) {
    std::vector<RodCase>& now = loaded_.spec.cases;
    std::vector<RodCase>& next = l.spec.cases;
    bool same_cases = now.size() == next.size();
    for (std::size_t i = 0; same_cases && i < now.size(); ++i) same_cases = now[i].controller == next[i].controller;
    if (!same_cases) {
      throw InputError(path_ + ": key '" + key + "': changes the cases (controllers x tip masses) while the session "
                       "runs; reset() it first");
    }
    // A case matched already keeps the b found then; a case that becomes b = "match" now (the GUI's
    // "Match PD to PHD") is identified now, as the batch does, with the present parameters.
    RodSpec newly = l.spec;
    bool any_new = false;
    for (std::size_t i = 0; i < next.size(); ++i) {
      newly.cases[i].match_pd_damping = next[i].match_pd_damping && !now[i].match_pd_damping;
      any_new = any_new || newly.cases[i].match_pd_damping;
      if (next[i].match_pd_damping && now[i].match_pd_damping) next[i].law.pd.b_Nms_per_rad = now[i].law.pd.b_Nms_per_rad;
    }
    if (any_new) {
      resolve_matched_damping(newly, l.seed);
      for (std::size_t i = 0; i < next.size(); ++i) {
        if (newly.cases[i].match_pd_damping) next[i].law.pd.b_Nms_per_rad = newly.cases[i].law.pd.b_Nms_per_rad;
      }
    }
    for (std::size_t i = 0; i < next.size(); ++i) {
      RodCaseSim& sim = *sims_[i];
      sim.set_spec(l.spec);
      sim.set_law(next[i].law);
      if (next[i].tip_mass_kg != now[i].tip_mass_kg) {
        sim.set_model(load_rod_model(l.spec, next[i].tip_mass_kg), next[i].tip_mass_kg);
      }
      next[i].name = now[i].name;  // a case keeps its name (and folder) when its mass changes
    }
  }

  // The plant model with tip mass m [kg] (no meshes), one per mass.
  std::shared_ptr<const physics::RobotModel> plant_model(double m) {
    auto& model = plant_models_[m];
    if (!model) model = load_rod_model(loaded_.spec, m);
    return model;
  }

  // Where case c stands in the scene (RodSceneBuilder's rig pose).
  Eigen::Isometry3d rig_pose(int c) const {
    const double m = sims_.at(static_cast<std::size_t>(c))->rod_case().tip_mass_kg;
    if (!drawn_.count(m)) drawn_[m] = load_rod_model(loaded_.spec, m, true);
    Eigen::Isometry3d pose = render::stand_on_ground(*drawn_[m]);
    pose.translation().x() += loaded_.media.rig_spacing_m * double(c);
    return pose;
  }

  // Case c's drawn model and its link poses in the scene, at the drawn state (scene()'s).
  const physics::RobotModel& drawn_poses(int c, std::vector<Eigen::Isometry3d>& poses) const {
    const RodCaseSim& sim = *sims_.at(static_cast<std::size_t>(c));
    const Eigen::Isometry3d root = rig_pose(c);
    const physics::RobotModel& model = *drawn_.at(sim.rod_case().tip_mass_kg);
    Eigen::VectorXd q;
    physics::rod_dof_positions(model, tick_ == 0 ? sim.q_rad() : sim.last().q_rad, q);
    physics::forward_kinematics(model, root, q, poses);
    return model;
  }

  // The mouse spring as an arrow from the picked point toward the target, 0.02 m per newton up to 0.5 m.
  static void add_spring_arrow(const std::optional<LinkSpringState>& st, render::Scene& scene) {
    if (!st) return;
    const Eigen::Vector3d f = st->force_world_N;
    const double n = f.norm();
    if (!(n > 1e-9) || !std::isfinite(n)) return;
    const double length_m = std::min(0.5, 0.02 * n);
    scene.arrows.push_back({st->point_world_m, f / n * length_m, 0.006, {0.95, 0.55, 0.05, 1.0}});
  }

  const std::string kind_ = "rod";
  std::map<double, std::shared_ptr<const physics::RobotModel>> plant_models_;  // per tip mass
  std::string path_;
  std::vector<std::string> overrides_;
  Loaded loaded_;
  std::vector<std::unique_ptr<RodCaseSim>> sims_;
  std::vector<std::array<double, 15>> values_;
  std::int64_t tick_ = 0;
  std::vector<RodCaseSim::CustomLaw> custom_;  // per case: set_custom_law's, empty for the file's law
  mutable std::map<double, std::shared_ptr<const physics::RobotModel>> drawn_;  // with meshes, per tip mass
};

}  // namespace

void set_rod_custom_law(Session& session, int c, RodCaseSim::CustomLaw law) {
  auto* rod = dynamic_cast<RodSession*>(&session);
  if (rod == nullptr) throw InputError("a law of your own runs only in a rod session (this one is '" + session.kind() + "')");
  rod->set_custom_law(c, std::move(law));
}

std::unique_ptr<Session> open_rod_session(const std::string& path, const RunOptions& options) {
  std::vector<std::string> overrides = options.overrides;
  if (options.seed) overrides.push_back("seed=" + std::to_string(*options.seed));  // --seed wins over the file
  return std::make_unique<RodSession>(path, std::move(overrides));
}

}  // namespace phd::exp
