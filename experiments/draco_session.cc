// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/draco_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>

#include "experiments/draco_keys.h"
#include "experiments/draco_media.h"
#include "experiments/draco_summary.h"
#include "experiments/experiment.h"
#include "physics/draco_robot.h"
#include "physics/errors.h"
#include "render/pick.h"

namespace phd::exp {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double tilt_deg(const Eigen::Matrix3d& R) { return std::acos(std::clamp(R(2, 2), -1.0, 1.0)) * kRadToDeg; }

physics::WorldOptions world_options(const DracoSpec& spec) {
  physics::WorldOptions wo;
  wo.dt_s = spec.dt_s;
  wo.gravity_mps2 = Eigen::Vector3d(0.0, 0.0, -spec.gravity_mps2);
  wo.solver_iterations = spec.solver_iterations;
  wo.ground_plane = true;
  wo.ground_friction = spec.ground_friction;
  return wo;
}

// The spec without its per-case lists (a case keeps only its own parameters).
DracoSpec case_parameters(const DracoSpec& spec) {
  DracoSpec s = spec;
  s.controllers.clear();
  s.cases.clear();
  return s;
}

}  // namespace

DracoCaseSim::DracoCaseSim(const DracoSpec& spec, const DracoCase& dc, std::shared_ptr<const physics::RobotModel> plant,
                           std::shared_ptr<const physics::RobotModel> nominal)
    : spec_(case_parameters(spec)), case_(dc), nominal_(std::move(nominal)) {
  const int n = nominal_->num_dofs;
  steps_ = spec_.steps();
  const physics::WorldOptions wo = world_options(spec_);
  world_ = std::make_unique<physics::World>(wo);
  const physics::draco::Layout& layout = spec_.layout;
  const Eigen::VectorXd q0 = physics::draco::nominal_joint_positions(*nominal_, spec_.knee_rad, layout);
  const Eigen::Isometry3d root0 = physics::draco::standing_root_pose(*nominal_, q0, 0.0, layout);
  body_ = world_->add_body(plant, physics::draco::body_options(*plant, root0, layout));
  world_->set_joint_state(body_, q0, Eigen::VectorXd::Zero(n));
  torso_link_ = plant->link_index(layout.torso);
  lfoot_ = plant->link_index(layout.feet[physics::draco::kLeft].link);
  rfoot_ = plant->link_index(layout.feet[physics::draco::kRight].link);
  payload_link_ = plant->link_index(spec_.payload_link);
  payload_link_mass0_kg_ = nominal_->links[payload_link_].inertial.mass_kg;

  physics::ControlModelOptions mo = physics::draco::control_model_options(*nominal_, layout);
  mo.gravity_mps2 = wo.gravity_mps2;
  cmodel_ = physics::make_control_model(spec_.control_model, nominal_, mo);  // nominal: payload unknown
  wbc_ = std::make_unique<ctrl::WholeBodyController>(case_.wbc, n);
  cmodel_->set_state_from_world(*world_, body_);
  cmodel_->update(st_);
  for (size_t f = 0; f < st_.frames.size(); ++f) {
    if (st_.frames[f].name == "torso") torso_frame_ = static_cast<int>(f);
    if (st_.frames[f].name == "left_foot") lf_frame_ = static_cast<int>(f);
    if (st_.frames[f].name == "right_foot") rf_frame_ = static_cast<int>(f);
  }
  k_contacts_ = static_cast<int>(st_.contacts.size());
  refs_.com_position_m = st_.com_world_m;
  torso_q0_ = Eigen::Quaterniond(st_.frames[torso_frame_].world_from_frame.linear());
  refs_.torso_orientation = torso_q0_;
  refs_.posture_rad = q0;
  torso_z0_ = st_.frames[torso_frame_].world_from_frame.translation().z();
  anchor_.assign(k_contacts_, Eigen::Vector2d::Zero());
  anchored_.assign(k_contacts_, 0);
  tau_.resize(n);
  where_ = "case '" + case_.name + "'";
  tick_.state = &st_;
  tick_.com_target_m = &refs_.com_position_m;
}

void DracoCaseSim::update(const DracoSpec& spec, const DracoCase& dc, bool restart_controller) {
  spec_ = case_parameters(spec);
  steps_ = spec_.steps();
  if (dc.payload_kg != case_.payload_kg) {
    world_->set_link_mass(body_, payload_link_, payload_link_mass0_kg_ + dc.payload_kg);
  }
  case_ = dc;
  if (restart_controller) wbc_ = std::make_unique<ctrl::WholeBodyController>(case_.wbc, nominal_->num_dofs);
  where_ = "case '" + case_.name + "'";
}

void DracoCaseSim::compute_disturbance(double t) {
  double pitch_ref = 0.0, push = 0.0;
  if (spec_.disturbance == DracoDisturbance::kTorsoPitchImpulse && t >= spec_.impulse_time_s &&
      t < spec_.impulse_time_s + spec_.impulse_width_s) {
    pitch_ref = spec_.impulse_rad_s / spec_.impulse_width_s;
  }
  refs_.torso_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(pitch_ref, Eigen::Vector3d::UnitY())) * torso_q0_;
  for (const Pulse& p : live_.pitch_impulses) pitch_ref += p.value(t);
  if (!live_.pitch_impulses.empty()) {
    refs_.torso_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(pitch_ref, Eigen::Vector3d::UnitY())) * torso_q0_;
    std::erase_if(live_.pitch_impulses, [&](const Pulse& p) { return t >= p.start_s + p.width_s; });
  }
  if (spec_.disturbance == DracoDisturbance::kSinePush && t >= spec_.push_start_s && live_.file_sine_push) {
    const double period_s = 1.0 / spec_.push_frequency_hz;
    push = spec_.push_amplitude_N * std::sin(2.0 * M_PI * (t - spec_.push_start_s) / period_s);
  }
  for (const Pulse& p : live_.pushes) push += p.value(t);
  std::erase_if(live_.pushes, [&](const Pulse& p) { return t >= p.start_s + p.width_s; });
  if (live_.sine_on) {
    push += live_.sine_amplitude_N * std::sin(live_.sine_phase_rad);
    live_.sine_phase_rad = std::fmod(live_.sine_phase_rad + 2.0 * M_PI * live_.sine_f_hz * spec_.dt_s, 2.0 * M_PI);
  }
  tick_.pitch_ref_rad = pitch_ref;
  tick_.push_N = push;
}

std::span<const InputSpec> draco_inputs() {
  static const std::vector<InputSpec> specs{
      {.name = "push", .description = "a vertical push impulse through the true COM (+z up), from now",
       .args = {{"impulse_Ns", -20.0, -500.0, 500.0, "push impulse (the pulse's area) [N s]"},
                {"width_s", 0.1, 1e-3, 2.0, "pulse width [s]"}}},
      {.name = "sine_push", .description = "a vertical sine push through the COM from now (replaces the file's)",
       .args = {{"amplitude_N", 50.0, 0.0, 2000.0, "force amplitude [N]"}, {"f_hz", 1.0, 0.01, 50.0, "frequency [Hz]"}}},
      {.name = "push_off", .description = "stops the sine push: the file's and the live one", .args = {}},
      {.name = "hip_impulse", .description = "the Fig. 7 hip-pitch impulse: a torso pitch reference pulse, from now",
       .args = {{"impulse_rad_s", 0.005, -1.0, 1.0, "pitch impulse (the pulse's area) [rad s]"},
                {"width_s", 0.05, 1e-3, 1.0, "pulse width [s]"}}},
      {.name = "payload", .description = "the case's torso payload, changed in the running World (state kept)",
       .args = {{"payload_kg", 0.0, 0.0, 50.0, "payload on the payload link [kg]"}}, .per_case_setting = true},
  };
  return specs;
}

void DracoCaseSim::start_input(const std::string& name, const std::map<std::string, double>& args) {
  // A pulse over whole ticks, its edges half a tick from them (t = i dt is rounded).
  auto pulse = [&](double impulse, double width_s) {
    const double ticks = std::max(1.0, std::round(width_s / spec_.dt_s));
    return Pulse{.impulse = impulse, .start_s = (static_cast<double>(i_) - 0.5) * spec_.dt_s, .width_s = ticks * spec_.dt_s};
  };
  if (name == "push") {
    live_.pushes.push_back(pulse(args.at("impulse_Ns"), args.at("width_s")));
  } else if (name == "sine_push") {
    if (!live_.sine_on) live_.sine_phase_rad = 0.0;
    live_.sine_on = true;
    live_.sine_amplitude_N = args.at("amplitude_N");
    live_.sine_f_hz = args.at("f_hz");
    live_.file_sine_push = false;
  } else if (name == "push_off") {
    live_.sine_on = false;
    live_.file_sine_push = false;
  } else if (name == "hip_impulse") {
    live_.pitch_impulses.push_back(pulse(args.at("impulse_rad_s"), args.at("width_s")));
  } else {
    throw InputError("input '" + name + "': not a disturbance of DRACO");
  }
}

void DracoCaseSim::check_torques(double t) const {
  const ctrl::WbcOutput& out = wbc_->output();
  for (int d = 0; d < nominal_->num_dofs; ++d) {
    if (!std::isfinite(out.tau_act_Nm[d])) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "%s: controller torque not finite at t = %.3f s, joint '%s'", where_.c_str(), t,
                    nominal_->joints[nominal_->dof_joints[d]].name.c_str());
      throw SimulationError(buf);
    }
  }
}

// Torso height and tilt, the slip of contact points anchored at touchdown, the feet's tilt and height.
void DracoCaseSim::measure_balance() {
  const Eigen::Isometry3d& Xt = st_.frames[torso_frame_].world_from_frame;
  tick_.torso_z_m = Xt.translation().z();
  tick_.torso_tilt_deg = tilt_deg(Xt.linear());
  double slip_now = 0.0;
  foot_low_m_[0] = foot_low_m_[1] = std::numeric_limits<double>::infinity();
  for (int p = 0; p < k_contacts_; ++p) {
    const Eigen::Vector3d& x = st_.contacts[p].position_world_m;
    const int foot = st_.contacts[p].name.rfind("left", 0) == 0 ? 0 : 1;
    foot_low_m_[foot] = std::min(foot_low_m_[foot], x.z());
    if (x.z() < spec_.contact_height_m) {
      if (!anchored_[p]) {
        anchor_[p] = x.head<2>();
        anchored_[p] = 1;
      }
      slip_now = std::max(slip_now, (x.head<2>() - anchor_[p]).norm());
    } else {
      anchored_[p] = 0;
    }
  }
  tick_.slip_m = slip_now;
  tick_.foot_tilt_deg[0] = tilt_deg(st_.frames[lf_frame_].world_from_frame.linear());
  tick_.foot_tilt_deg[1] = tilt_deg(st_.frames[rf_frame_].world_from_frame.linear());
}

void DracoCaseSim::check_fall(double t) {
  std::string reason;
  if (tick_.torso_z_m < torso_z0_ - spec_.fall_height_drop_m) {
    reason = "torso height dropped by more than fall.height_drop_m";
  } else if (tick_.torso_tilt_deg > spec_.fall_tilt_deg) {
    reason = "torso tilt beyond fall.torso_tilt_deg";
  }
  for (int f = 0; f < 2 && reason.empty(); ++f) {
    const bool fault = tick_.foot_tilt_deg[f] > spec_.fall_foot_tilt_deg || foot_low_m_[f] > spec_.fall_foot_lift_m;
    foot_fault_s_[f] = fault ? foot_fault_s_[f] + spec_.dt_s : 0.0;
    if (foot_fault_s_[f] > spec_.fall_foot_time_s) {
      reason = std::string(f == 0 ? "left" : "right") + " foot lifted or tilted beyond fall limits for longer than fall.foot_time_s";
    }
  }
  if (!reason.empty()) {
    fell_ = true;
    fall_time_s_ = t;
    fall_reason_ = reason;
  }
  tick_.fell = fell_;
}

void DracoCaseSim::hold_spring(const std::optional<LinkSpring>& spring) {
  if (!spring) {
    spring_.reset();
    spring_state_.reset();
    spring_x_prev_m_.reset();
    return;
  }
  const physics::RobotModel& m = world_->model(body_);
  const int link = m.link_index(spring->link);
  if (link < 0) throw InputError(where_ + ": link '" + spring->link + "': not a link of the robot");
  if (!(std::isfinite(spring->stiffness_per_s2) && spring->stiffness_per_s2 > 0.0)) {
    throw InputError(where_ + ": spring stiffness: expected a number > 0 (1/s^2)");
  }
  if (link != spring_link_ || !spring_) spring_x_prev_m_.reset();
  // The subtree's mass: the link and everything its child joints carry.
  double mass_kg = 0.0;
  std::vector<int> todo{link};
  while (!todo.empty()) {
    const int l = todo.back();
    todo.pop_back();
    mass_kg += m.links[static_cast<std::size_t>(l)].inertial.mass_kg;
    for (int j : m.links[static_cast<std::size_t>(l)].child_joints) todo.push_back(m.joints[static_cast<std::size_t>(j)].child_link);
  }
  spring_ = spring;
  spring_link_ = link;
  spring_mass_kg_ = mass_kg;
}

void DracoCaseSim::apply_and_step() {
  world_->set_joint_torques(body_, tau_);
  if (spring_) {
    // F = -k m (x - x_target) - 2 sqrt(k) m v at the point; v from its motion over the last tick.
    const Eigen::Vector3d x = world_->link_pose(body_, spring_link_) * spring_->point_link_m;
    const Eigen::Vector3d v = spring_x_prev_m_ ? Eigen::Vector3d((x - *spring_x_prev_m_) / spec_.dt_s) : Eigen::Vector3d::Zero();
    spring_x_prev_m_ = x;
    const double k = spring_->stiffness_per_s2, m = spring_mass_kg_;
    const Eigen::Vector3d f = -k * m * (x - spring_->target_world_m) - 2.0 * std::sqrt(k) * m * v;
    world_->add_external_force(body_, spring_link_, f, x);
    spring_state_ = LinkSpringState{.point_world_m = x, .target_world_m = spring_->target_world_m, .force_world_N = f};
  }
  if (tick_.push_N != 0.0) {
    const Eigen::Vector3d& com = tick_.com_true_m;  // the true (plant) COM, this tick's state
    world_->add_external_force(body_, torso_link_, Eigen::Vector3d(0.0, 0.0, tick_.push_N),
                               Eigen::Vector3d(com.x(), com.y(), tick_.torso_z_m));
  }
  world_->step();
}

const DracoTick& DracoCaseSim::step() {
  const std::int64_t i = i_;
  const double t = static_cast<double>(i) * spec_.dt_s;
  try {
    world_->check_state(body_);
  } catch (const SimulationError& e) {
    throw SimulationError(where_ + ": " + e.what());
  }
  cmodel_->set_state_from_world(*world_, body_);
  cmodel_->set_time(t);
  cmodel_->update(st_);
  tick_.i = i;
  tick_.t_s = t;
  compute_disturbance(t);
  tick_.com_true_m = world_->center_of_mass(body_);
  tick_.out = &wbc_->update(st_, refs_);
  check_torques(t);
  tau_ = tick_.out->tau_act_Nm;
  measure_balance();
  tick_.contacts_read = contacts_every_ > 0 && i % contacts_every_ == 0;
  tick_.foot_fz_N[0] = tick_.foot_fz_N[1] = 0.0;
  if (tick_.contacts_read) {
    for (const physics::ContactInfo& ci : world_->contacts(body_)) {
      if (ci.link == lfoot_) tick_.foot_fz_N[0] += ci.force_world_N.z();
      if (ci.link == rfoot_) tick_.foot_fz_N[1] += ci.force_world_N.z();
    }
  }
  check_fall(t);
  ++i_;
  if (!fell_) apply_and_step();
  return tick_;
}

std::vector<std::string> draco_columns(const physics::RobotModel& nominal, const ctrl::FloatingBaseState& state) {
  std::vector<std::string> c{"t_s", "base_x_m", "base_y_m", "base_z_m", "base_qw", "base_qx", "base_qy", "base_qz",
                             "com_x_m", "com_y_m", "com_z_m", "torso_pitch_ref_rad", "push_force_z_N"};
  for (int d = 0; d < nominal.num_dofs; ++d) {
    const std::string& jn = nominal.joints[nominal.dof_joints[d]].name;
    for (const char* what : {"q_rad", "q_des_rad", "tau_act_Nm", "tau_ll_Nm", "tau_wbc_Nm"}) c.push_back(jn + "_" + what);
  }
  for (const auto& contact : state.contacts) {
    for (const char* a : {"fx_N", "fy_N", "fz_N"}) c.push_back("qp_" + contact.name + "_" + a);
  }
  for (const char* s : {"sim_left_foot_fz_N", "sim_right_foot_fz_N", "qp_status", "qp_iterations", "qp_failures_total",
                        "foot_slip_m", "left_foot_tilt_deg", "right_foot_tilt_deg"}) {
    c.push_back(s);
  }
  return c;
}

void draco_row(const DracoTick& tk, double* row) {
  const ctrl::FloatingBaseState& st = *tk.state;
  const ctrl::WbcOutput& out = *tk.out;
  double* r = row;
  *r++ = tk.t_s;
  const Eigen::Quaterniond bq(st.world_from_base.linear());
  const Eigen::Vector3d& x = st.world_from_base.translation();
  for (double v : {x.x(), x.y(), x.z(), bq.w(), bq.x(), bq.y(), bq.z()}) *r++ = v;
  for (int k = 0; k < 3; ++k) *r++ = st.com_world_m[k];
  *r++ = tk.pitch_ref_rad;
  *r++ = tk.push_N;
  for (int d = 0; d < st.q_joints.size(); ++d) {
    *r++ = st.q_joints[d];
    *r++ = out.q_des_rad[d];
    *r++ = out.tau_act_Nm[d];
    *r++ = out.tau_ll_spring_Nm[d] + out.tau_ll_damping_Nm[d];
    *r++ = out.tau_wbc_Nm[d];
  }
  for (Eigen::Index p = 0; p < 3 * static_cast<Eigen::Index>(st.contacts.size()); ++p) *r++ = out.contact_forces_N[p];
  *r++ = tk.foot_fz_N[0];
  *r++ = tk.foot_fz_N[1];
  *r++ = static_cast<double>(static_cast<int>(out.qp_status));
  *r++ = out.qp_iterations;
  *r++ = static_cast<double>(out.qp_failures_total);
  *r++ = tk.slip_m;
  *r++ = tk.foot_tilt_deg[0];
  *r++ = tk.foot_tilt_deg[1];
}

}  // namespace phd::exp

// ---- DracoSession -------------------------------------------------------------------------------------

namespace phd::exp {
namespace {

// A file read with overrides: every draco key, checked, with the models it names.
struct DracoFile {
  std::optional<Config> config;
  DracoSpec spec;
  std::shared_ptr<const physics::RobotModel> nominal;
  AnalysisJoints aj;
  MediaSpec media;
  DracoPlants plants;
  std::vector<Eigen::Vector4d> rgba;  // [cases] their colours, fixed by the spec (the GUI asks every frame)
};

DracoFile read_file(const std::string& path, const std::vector<std::string>& overrides) {
  DracoFile f;
  f.config.emplace(Config::load_file(path, overrides));
  Config& c = *f.config;
  const KeyTable& t = draco_keys();
  c.text(t, "name", {.def = KeyDefault(std::filesystem::path(path).stem().string())});
  c.text(t, "description");
  c.text(t, "kind");
  c.integer(t, "seed");
  f.spec = read_draco_spec(c);
  f.nominal = physics::draco::load(f.spec.urdf_path, f.spec.layout_spec, false, draco_urdf_options(f.spec));
  f.aj = read_analysis(c, *f.nominal, f.spec.layout);
  f.media = read_media_spec(c, draco_keys(), draco_media_defaults());
  c.check_unknown_keys();
  f.plants = load_plants(f.spec, f.nominal);
  for (int ci = 0; ci < static_cast<int>(f.spec.cases.size()); ++ci) f.rgba.push_back(draco_case_rgba(f.spec, ci));
  return f;
}

// PD dampings matched by impulse overshoot, as the batch runner finds them (the match targets run first).
void tune(DracoFile& f) {
  if (!f.spec.matched_by_overshoot()) return;
  Progress quiet("draco", false);
  const DracoNeeds needs(f.spec, f.aj, f.nominal->num_dofs);
  std::map<int, CaseResult> targets;
  auto target = [&](int ci) -> const CaseResult& {
    auto it = targets.find(ci);
    if (it == targets.end()) {
      const DracoCase& dc = f.spec.cases[ci];
      it = targets.emplace(ci, simulate_case(f.spec, dc, f.plants.at(dc.payload_kg), f.nominal, needs, quiet, "", 0, 0, nullptr)).first;
    }
    return it->second;
  };
  tune_overshoot_matches(f.spec, target, f.plants, f.nominal, needs, f.aj.hip_dof, quiet);
  for (DracoCase& dc : f.spec.cases) {
    const DracoController& k = f.spec.controller_of(dc);
    if (k.match_by == MatchBy::kImpulseOvershoot) dc = with_damping_scale(dc, k.damping_scale);
  }
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// Keys a running case takes between two ticks.
bool live_key(const std::string& key) {
  for (const char* p : {"controller.", "wbc.", "disturbance.", "fall.", "balance."}) {
    if (starts_with(key, p)) return true;
  }
  return key == "robot.payloads_kg";
}

class DracoSession final : public Session {
 public:
  DracoSession(std::string path, std::vector<std::string> overrides)
      : path_(std::move(path)), overrides_(std::move(overrides)), file_(read_file(path_, overrides_)) {
    tune(file_);
    build();
  }

  const std::string& kind() const override { return kind_; }
  const KeyTable& keys() const override { return draco_keys(); }
  int num_cases() const override { return static_cast<int>(sims_.size()); }
  const std::string& case_name(int c) const override { return file_.spec.cases.at(c).name; }
  Eigen::Vector4d case_rgba(int c) const override { return file_.rgba.at(static_cast<std::size_t>(c)); }
  double dt_s() const override { return file_.spec.dt_s; }
  std::int64_t total_ticks() const override { return file_.spec.steps(); }
  std::int64_t tick() const override { return tick_; }
  double time_s() const override { return tick_ > 0 ? static_cast<double>(tick_ - 1) * file_.spec.dt_s : 0.0; }
  const std::vector<std::string>& channels() const override { return channels_; }
  std::span<const double> sample(int c) const override { return samples_.at(c); }
  std::string resolved_toml() const override { return file_.config->resolved_toml(); }

  // The live payloads and controllers folded into robot.payloads_kg and cases.controllers (case i runs
  // slot i / payloads of cases.controllers on payload i % payloads, build_cases' order).
  std::string settings_toml(std::vector<std::string>* not_saved) const override {
    const std::vector<double>& payloads = file_.spec.payloads_kg;
    const std::size_t per = payloads.size();
    std::vector<std::string> file_p, file_k, live_p, live_k;
    std::vector<int> slot_p, slot_k;
    std::map<std::string, double> number;  // each text back to its value, without a parse
    for (double m : payloads) {
      file_p.push_back(Config::format_number(m));
      number[file_p.back()] = m;
    }
    for (std::size_t i = 0; i < file_.spec.cases.size(); ++i) {
      const DracoCase now = case_now(i);
      if (i % per == 0) file_k.push_back(file_.spec.cases[i].controller);
      live_p.push_back(Config::format_number(now.payload_kg));
      number[live_p.back()] = now.payload_kg;
      live_k.push_back(now.controller);
      slot_p.push_back(static_cast<int>(i % per));
      slot_k.push_back(static_cast<int>(i / per));
    }
    std::vector<UnsavedCase> unsaved_p, unsaved_k;
    const std::vector<std::string> saved_p = fold_case_values(file_p, slot_p, live_p, &unsaved_p);
    std::vector<std::string> saved_k = fold_case_values(file_k, slot_k, live_k, &unsaved_k);
    std::vector<std::string> lines;
    for (const UnsavedCase& u : unsaved_p) {
      const auto i = static_cast<std::size_t>(u.case_index);
      const std::string where = "robot.payloads_kg[" + std::to_string(i % per) + "]";
      lines.push_back(case_name(u.case_index) + "'s payload " + live_p[i] + " kg: " +
                      (u.twice ? where + " cannot repeat another element's payload"
                               : where + " is every controller's (move all its cases together)"));
    }
    std::vector<double> values;
    for (const std::string& m : saved_p) values.push_back(number.at(m));
    std::vector<std::string> next = overrides_;
    if (saved_p != file_p) next.push_back("robot.payloads_kg=" + toml_float_list(values));
    std::string text = next.size() > overrides_.size() ? read_file(path_, next).config->resolved_toml()
                                                       : file_.config->resolved_toml();
    std::string refused;  // why the file refuses the new cases.controllers, if it does
    if (saved_k != file_k) {
      std::string list;
      for (const std::string& k : saved_k) list += (list.empty() ? "\"" : ", \"") + k + "\"";
      next.push_back("cases.controllers=[" + list + "]");
      try {
        text = read_file(path_, next).config->resolved_toml();
      } catch (const InputError& e) {  // e.g. a match_to no longer listed: the file's controllers stay
        refused = e.what();
        unsaved_k.clear();
        for (std::size_t i = 0; i < live_k.size(); ++i) {
          if (live_k[i] != file_k[i / per]) unsaved_k.push_back({static_cast<int>(i), false});
        }
      }
    }
    for (const UnsavedCase& u : unsaved_k) {
      const auto i = static_cast<std::size_t>(u.case_index);
      const std::string where = "cases.controllers[" + std::to_string(i / per) + "]";
      lines.push_back(case_name(u.case_index) + "'s controller " + live_k[i] + ": " +
                      (!refused.empty() ? refused
                       : u.twice ? where + " cannot repeat another element's controller"
                                 : where + " is every payload's (switch all its cases together)"));
    }
    if (not_saved) not_saved->insert(not_saved->end(), lines.begin(), lines.end());
    return text;
  }

  void step(std::int64_t n) override {
    for (std::int64_t k = 0; k < n && tick_ < total_ticks(); ++k) {
      for (std::size_t c = 0; c < sims_.size(); ++c) {
        if (sims_[c]->done()) continue;
        const DracoTick& t = sims_[c]->step();
        draco_row(t, samples_[c].data());
        const std::optional<LinkSpringState>& spring = sims_[c]->spring_state();
        double* own = samples_[c].data() + samples_[c].size() - 4;
        for (int a = 0; a < 3; ++a) own[a] = spring ? spring->force_world_N[a] : 0.0;
        own[3] = t.fell ? 1.0 : 0.0;
        poses_[c] = {t.state->world_from_base, t.state->q_joints, t.com_true_m, t.push_N, t.i};
      }
      ++tick_;
    }
  }

  void reset() override { build(); }

  void set(const std::string& key, const std::string& value) override {
    if (draco_keys().find(key) == nullptr && !starts_with(key, "render.")) {
      throw InputError(file_.config->source() + ": key '" + key +
                       "': not a key of a draco experiment (`phdlab keys draco_stand` lists them)");
    }
    const bool live = live_key(key);
    if (!live && tick_ > 0) {
      throw InputError(file_.config->source() + ": key '" + key +
                       "' cannot change while the session runs: reset, then set it before the first step");
    }
    std::vector<std::string> overrides = overrides_;
    overrides.push_back(key + "=" + value);
    DracoFile next = read_file(path_, overrides);
    if (live && next.spec.cases.size() != file_.spec.cases.size()) {
      throw InputError(file_.config->source() + ": key '" + key + "': expected as many values as now (" +
                       std::to_string(file_.spec.payloads_kg.size()) + ") while the session runs: reset to change the cases");
    }
    if (live && !starts_with(key, "fall.") && !starts_with(key, "balance.")) tune(next);
    else if (live) next.spec = with_scales_of(file_.spec, std::move(next.spec));
    std::vector<double> scales;
    for (const DracoCase& dc : file_.spec.cases) scales.push_back(file_.spec.controller_of(dc).damping_scale);
    overrides_ = std::move(overrides);
    file_ = std::move(next);
    if (!live) return build();
    const bool laws = starts_with(key, "controller.") || starts_with(key, "wbc.");
    for (std::size_t c = 0; c < sims_.size(); ++c) {
      const DracoCase dc = case_now(c);
      const bool rescaled = file_.spec.controller_of(dc).damping_scale != scales[c];  // a new overshoot match
      sims_[c]->update(file_.spec, dc, laws || rescaled);
    }
  }

  // draco_inputs() and "controller": the case's controller, one of the file's (cases.controllers).
  std::span<const InputSpec> inputs() const override { return inputs_; }

  void input(const std::string& name, const std::map<std::string, double>& given, int c) override {
    std::map<std::string, double> args = given;
    check_input(inputs_, name, args);
    if (c < -1 || c >= num_cases()) {
      throw InputError("input '" + name + "': case " + std::to_string(c) + ": expected -1 (every case) or 0.." +
                       std::to_string(num_cases() - 1));
    }
    const std::size_t first = c < 0 ? 0 : static_cast<std::size_t>(c);
    const std::size_t last = c < 0 ? sims_.size() : first + 1;
    for (std::size_t i = first; i < last; ++i) {
      if (name == "payload") {
        live_payload_kg_[i] = args.at("payload_kg");
        sims_[i]->update(file_.spec, case_now(i), false);
      } else if (name == "controller") {
        // The first case of that controller gives its complete parameters (gains matched as built).
        const std::string& wanted = controller_names_.at(static_cast<std::size_t>(args.at("controller")));
        for (std::size_t j = 0; j < file_.spec.cases.size(); ++j) {
          if (file_.spec.cases[j].controller == wanted) live_controller_[i] = j;
        }
        sims_[i]->update(file_.spec, case_now(i), true);
      } else {
        sims_[i]->start_input(name, args);
      }
    }
  }

  // payload_kg (the case's, live), fell (0 or 1), k_Nm_per_rad:<joint>.
  double case_parameter(int c, const std::string& name) const override {
    const DracoCaseSim& sim = *sims_.at(static_cast<std::size_t>(c));
    if (name == "payload_kg") return sim.case_spec().payload_kg;
    if (name == "controller") {
      const auto it = std::find(controller_names_.begin(), controller_names_.end(), sim.case_spec().controller);
      if (it != controller_names_.end()) return static_cast<double>(it - controller_names_.begin());
    }
    if (name == "fell") return sim.fell() ? 1.0 : 0.0;
    // "k_Nm_per_rad:<joint>": the low-level (torque) law's stiffness of that joint.
    if (name.rfind("k_Nm_per_rad:", 0) == 0) {
      const std::string joint = name.substr(13);
      const physics::RobotModel& m = sim.nominal();
      const ctrl::JointLawParams& law = sim.case_spec().wbc.torque_law;
      for (int d = 0; d < m.num_dofs; ++d) {
        if (m.joints[m.dof_joints[d]].name != joint) continue;
        const auto i = static_cast<std::size_t>(d);
        if (law.type == ctrl::JointLawType::Phd && i < law.phd.size()) return law.phd[i].k_Nm_per_rad;
        if (law.type != ctrl::JointLawType::Phd && i < law.pd.size()) return law.pd[i].k_Nm_per_rad;
      }
    }
    return Session::case_parameter(c, name);
  }

  bool takes_link_springs() const override { return true; }
  // Springs in scene coordinates: each case's World stands at its rig offset in the scene.
  void hold_link_spring(int c, const std::optional<LinkSpring>& spring) override {
    DracoCaseSim& sim = *sims_.at(static_cast<std::size_t>(c));
    if (!spring) return sim.hold_spring(std::nullopt);
    LinkSpring in_world = *spring;
    in_world.target_world_m -= rig_offset(c);
    sim.hold_spring(in_world);
  }
  std::optional<LinkSpringState> link_spring(int c) const override {
    std::optional<LinkSpringState> st = sims_.at(static_cast<std::size_t>(c))->spring_state();
    if (st) st->point_world_m += rig_offset(c), st->target_world_m += rig_offset(c);
    return st;
  }
  std::optional<LinkPick> pick(const render::Ray& ray) const override {
    ensure_drawn();
    std::optional<LinkPick> best;
    for (int c = 0; c < num_cases(); ++c) {
      const std::vector<Eigen::Isometry3d>& poses = drawn_link_poses(c);
      render::Scene s;
      render::add_robot(s, *drawn_model_, poses);
      const std::optional<render::RayHit> hit = render::ray_hit(s, ray);
      if (!hit || (best && hit->distance_m >= best->distance_m)) continue;
      const auto link = static_cast<std::size_t>(s.items[hit->item].link);
      best = LinkPick{.case_index = c, .link = drawn_model_->links[link].name, .point_world_m = hit->point_m,
                      .point_link_m = poses[link].inverse() * hit->point_m, .distance_m = hit->distance_m};
    }
    return best;
  }
  std::vector<std::pair<std::string, Eigen::Vector3d>> link_origins(int c) const override {
    ensure_drawn();
    const std::vector<Eigen::Isometry3d>& poses = drawn_link_poses(c);
    std::vector<std::pair<std::string, Eigen::Vector3d>> out;
    for (std::size_t l = 0; l < drawn_model_->links.size(); ++l) out.emplace_back(drawn_model_->links[l].name, poses[l].translation());
    return out;
  }

  render::Scene scene() const override {
    if (!drawn_model_) {
      drawn_model_ = physics::draco::load(file_.spec.urdf_path, file_.spec.layout_spec, /*load_meshes=*/true,
                                           draco_urdf_options(file_.spec));
      builder_ = std::make_unique<DracoSceneBuilder>(file_.media, drawn_model_, sims_.size());
    }
    std::vector<DracoPoseTrace> traces(sims_.size());
    std::vector<const DracoPoseTrace*> ptrs;
    for (std::size_t c = 0; c < sims_.size(); ++c) {
      const Pose& p = poses_[c];
      traces[c].dt_s = file_.spec.dt_s;
      traces[c].start({}, static_cast<int>(p.q_rad.size()));
      traces[c].push(p.tick, p.base, p.q_rad, p.com_m, p.push_N);
      traces[c].finish(p.tick + 1);
      ptrs.push_back(&traces[c]);
    }
    render::Scene scene;
    builder_->build(ptrs, time_s(), scene);
    for (int c = 0; c < num_cases(); ++c) {
      const std::optional<LinkSpringState> st = link_spring(c);
      const double n = st ? st->force_world_N.norm() : 0.0;
      if (!(n > 1e-9) || !std::isfinite(n)) continue;
      // The mouse spring: from the picked point along its force, 2 mm per newton up to 0.6 m.
      scene.arrows.push_back({st->point_world_m, st->force_world_N / n * std::min(0.6, 0.002 * n), 0.008, {0.95, 0.55, 0.05, 1.0}});
    }
    return scene;
  }

 private:
  struct Pose {
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    Eigen::VectorXd q_rad;
    Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
    double push_N = 0.0;
    std::int64_t tick = 0;
  };

  // Fall and balance limits change no damping: the matched scales stay.
  static DracoSpec with_scales_of(const DracoSpec& now, DracoSpec next) {
    next.controllers = now.controllers;
    next.cases = now.cases;
    return next;
  }

  Eigen::Vector3d rig_offset(int c) const {
    ensure_drawn();
    return builder_->rig_offsets_m.at(static_cast<std::size_t>(c));
  }
  void ensure_drawn() const {
    if (!drawn_model_) (void)scene();
  }
  // Case c's link poses in the scene at the drawn state (the builder's last build is of scene()).
  const std::vector<Eigen::Isometry3d>& drawn_link_poses(int c) const {
    (void)scene();
    return builder_->link_poses.at(static_cast<std::size_t>(c));
  }

  // Case c as the file has it, with a payload set live (the "payload" input) kept.
  DracoCase case_now(std::size_t c) const {
    DracoCase dc = file_.spec.cases.at(c);
    if (const auto it = live_controller_.find(c); it != live_controller_.end()) {
      const DracoCase& other = file_.spec.cases.at(it->second);
      dc.controller = other.controller;
      dc.wbc = other.wbc;
    }
    if (const auto it = live_payload_kg_.find(c); it != live_payload_kg_.end()) dc.payload_kg = it->second;
    return dc;
  }

  // The "controller" input over the file's controllers, after draco_inputs().
  void make_inputs() {
    controller_names_.clear();
    for (const DracoCase& dc : file_.spec.cases) {
      if (std::find(controller_names_.begin(), controller_names_.end(), dc.controller) == controller_names_.end()) {
        controller_names_.push_back(dc.controller);
      }
    }
    const std::span<const InputSpec> base = draco_inputs();
    inputs_.assign(base.begin(), base.end());
    InputArg arg{"controller", 0.0, 0.0, static_cast<double>(controller_names_.size() - 1),
                 "the controller table (cases.controllers)"};
    inputs_.push_back({.name = "controller", .description = "the case's controller, from the next tick (restarted)",
                       .args = {arg}, .per_case_setting = true, .choices = controller_names_});
  }

  // Every case at t = 0 with the current parameters.
  void build() {
    live_payload_kg_.clear();  // reset: the file's payloads and controllers again
    live_controller_.clear();
    make_inputs();
    sims_.clear();
    samples_.clear();
    poses_.clear();
    for (const DracoCase& dc : file_.spec.cases) {
      sims_.push_back(std::make_unique<DracoCaseSim>(file_.spec, dc, file_.plants.at(dc.payload_kg), file_.nominal));
      sims_.back()->read_contacts_every(1);
      const DracoCaseSim& s = *sims_.back();
      poses_.push_back({s.state().world_from_base, s.state().q_joints, s.world().center_of_mass(s.body()), 0.0, 0});
    }
    channels_ = draco_columns(*file_.nominal, sims_.front()->state());
    // The session's own channels after the CSV's: the mouse spring's force (a disturbance, zero when
    // none is held), then the fall flag (the last).
    for (const char* a : {"perturb_force_x_N", "perturb_force_y_N", "perturb_force_z_N"}) channels_.push_back(a);
    channels_.push_back("fell");
    samples_.assign(sims_.size(), std::vector<double>(channels_.size(), 0.0));
    tick_ = 0;
    drawn_model_.reset();
    builder_.reset();
  }

  const std::string kind_ = "draco";
  std::string path_;
  std::vector<std::string> overrides_;
  DracoFile file_;
  std::vector<std::unique_ptr<DracoCaseSim>> sims_;
  std::vector<std::string> channels_;
  std::vector<std::vector<double>> samples_;
  std::vector<Pose> poses_;
  std::int64_t tick_ = 0;
  std::map<std::size_t, double> live_payload_kg_;  // per case, set by the "payload" input [kg]
  std::map<std::size_t, std::size_t> live_controller_;  // per case: the file case whose controller it runs
  std::vector<std::string> controller_names_;
  std::vector<InputSpec> inputs_;
  mutable std::shared_ptr<const physics::RobotModel> drawn_model_;
  mutable std::unique_ptr<DracoSceneBuilder> builder_;
};

}  // namespace

std::unique_ptr<Session> open_draco_session(const std::string& name_or_path, const RunOptions& options) {
  return std::make_unique<DracoSession>(resolve_experiment(name_or_path), options.overrides);
}

}  // namespace phd::exp
