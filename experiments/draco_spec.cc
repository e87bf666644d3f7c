// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/draco_spec.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "experiments/draco_keys.h"
#include "experiments/experiment.h"
#include "experiments/resources.h"
#include "physics/draco_robot.h"
#include "physics/errors.h"

namespace phd::exp {

const std::vector<std::string> kDracoLegJoints{"hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle"};

const char* to_string(AccelerationLaw v) { return v == AccelerationLaw::kPd ? "pd" : "phd"; }
const char* to_string(LowLevelLaw v) {
  return v == LowLevelLaw::kPd ? "pd" : v == LowLevelLaw::kPhd ? "phd" : "mass_dependent";
}
const char* to_string(MatchBy v) { return v == MatchBy::kInertia ? "inertia" : "impulse_overshoot"; }
const char* to_string(DracoDisturbance v) {
  return v == DracoDisturbance::kNone ? "none" : v == DracoDisturbance::kSinePush ? "sine_push" : "torso_pitch_impulse";
}

bool DracoSpec::matched_by_overshoot() const {
  return std::any_of(controllers.begin(), controllers.end(),
                     [](const DracoController& k) { return k.match_by == MatchBy::kImpulseOvershoot; });
}

const DracoController& DracoSpec::controller_of(const DracoCase& dc) const {
  for (const auto& k : controllers) {
    if (k.name == dc.controller) return k;
  }
  throw std::logic_error("draco: case without controller");
}

DracoController& DracoSpec::controller_of(const DracoCase& dc) {
  return const_cast<DracoController&>(static_cast<const DracoSpec&>(*this).controller_of(dc));
}

namespace {

template <class E>
E enum_of(Config& c, const std::string& key, std::initializer_list<E> values) {
  const std::string word = c.text(draco_keys(), key);
  for (E v : values) {
    if (word == to_string(v)) return v;
  }
  throw std::logic_error("draco: no enum value for " + key + " = " + word);
}

// [5] per leg joint, or [1] broadcast to all five; range and default from the table.
LegValues read_leg(Config& c, const std::string& key) {
  LegValues v = c.numbers(draco_keys(), key);
  if (v.size() == 1) v.assign(5, v[0]);
  if (v.size() != 5) c.fail(key, "1 or 5 numbers (hip_yaw, hip_roll, hip_pitch, knee, ankle)");
  return v;
}

DracoController read_controller(Config& c, const std::string& name) {
  const std::string p = "controller." + name;
  if (!c.has(p)) c.fail(p, "a [" + p + "] table for the controller listed in cases.controllers");
  const bool matched = c.has(p + ".match_to");
  DracoController s;
  s.name = name;
  s.acceleration = enum_of(c, p + ".acceleration", {AccelerationLaw::kPd, AccelerationLaw::kPhd});
  s.acc_k_per_s2 = read_leg(c, p + ".acc_k_per_s2");
  if (s.acceleration == AccelerationLaw::kPd) {
    if (!matched) s.acc_b_per_s = read_leg(c, p + ".acc_b_per_s");
  } else {
    s.acc_beta = read_leg(c, p + ".acc_beta");
    s.acc_n_radps2 = read_leg(c, p + ".acc_n_radps2");
    s.acc_d_radps = read_leg(c, p + ".acc_d_radps");
  }
  s.low_level = enum_of(c, p + ".low_level", {LowLevelLaw::kPd, LowLevelLaw::kPhd, LowLevelLaw::kMassDependent});
  s.ll_k_Nm_per_rad = read_leg(c, p + ".ll_k_Nm_per_rad");
  if (s.low_level == LowLevelLaw::kPd) {
    if (!matched) s.ll_b_Nms_per_rad = read_leg(c, p + ".ll_b_Nms_per_rad");
  } else if (s.low_level == LowLevelLaw::kPhd) {
    s.ll_beta = read_leg(c, p + ".ll_beta");
    s.ll_n_Nm = read_leg(c, p + ".ll_n_Nm");
    s.ll_d_radps = read_leg(c, p + ".ll_d_radps");
  } else {
    s.ll_zeta = c.number(draco_keys(), p + ".ll_zeta");
    for (double k : s.ll_k_Nm_per_rad) {
      if (!(k > 0.0)) c.fail(p + ".ll_k_Nm_per_rad", "numbers > 0 for mass_dependent (K positive definite)");
    }
  }
  if (matched) {
    s.match_to = c.text(draco_keys(), p + ".match_to");
    s.match_by = enum_of(c, p + ".match_by", {MatchBy::kInertia, MatchBy::kImpulseOvershoot});
    if (s.acceleration != AccelerationLaw::kPd && s.low_level != LowLevelLaw::kPd) {
      c.fail(p + ".match_to", "no match_to: it syncs PD dampings and this controller has no PD level");
    }
  }
  return s;
}

// Maps "dyn.qdd_weight: expected ..." from WbcParams::validate to the experiment key.
[[noreturn]] void fail_wbc(Config& c, const std::string& controller, const std::string& what) {
  const size_t colon = what.find(": ");
  const std::string field = colon == std::string::npos ? std::string() : what.substr(0, colon);
  std::string rest = colon == std::string::npos ? what : what.substr(colon + 2);
  if (rest.rfind("expected ", 0) == 0) rest = rest.substr(9);
  const size_t got = rest.rfind(", got ");
  if (got != std::string::npos) rest = rest.substr(0, got);  // Config::fail adds the value read
  static const std::map<std::string, std::string> keys{
      {"dyn.qdd_weight", "wbc.qdd_weight"},
      {"dyn.tangential_force_weight", "wbc.tangential_force_weight"},
      {"dyn.normal_force_weight", "wbc.normal_force_weight"},
      {"dyn.contact_acceleration_weight", "wbc.contact_acceleration_weight"},
      {"dyn.friction_coefficient", "wbc.friction_coefficient"},
      {"dyn.normal_force_max_N", "wbc.normal_force_max_N"},
      {"dyn.torque_min_Nm", "wbc.torque_min_Nm"},
      {"dyn.torque_max_Nm", "wbc.torque_max_Nm"},
      {"kin.singular_value_threshold", "wbc.singular_value_threshold"},
      {"output_torque_limit_Nm", "wbc.output_torque_limit_Nm"},
  };
  auto it = keys.find(field);
  if (it != keys.end()) c.fail(it->second, rest);
  c.fail("controller." + controller, "valid whole-body controller parameters (" + what + ")");
}

// A MuJoCo/DART refusal (a message about the MJCF generated from the URDF, over several lines) as one
// line naming the user's URDF.
[[noreturn]] void refuse_control_model(const std::string& urdf_path, physics::ControlModelLibrary library,
                                       const std::string& why) {
  std::string w = why;
  if (w.rfind(urdf_path + ": ", 0) == 0) w = w.substr(urdf_path.size() + 2);
  std::string line;
  for (char ch : w) {
    if (ch == '\n' || ch == '\r') {
      if (!line.empty() && line.back() != ' ') line += "; ";
    } else {
      line += ch;
    }
  }
  while (!line.empty() && (line.back() == ' ' || line.back() == ';')) line.pop_back();
  throw InputError(urdf_path + ": the whole-body controller's " + physics::to_string(library) +
                   " model cannot be built from this URDF: " + line);
}

// The WBC's model of the robot, updated at q0 into st: where a URDF first meets MuJoCo or DART.
void build_control_model(const std::string& urdf_path, physics::ControlModelLibrary library,
                         const std::shared_ptr<const physics::RobotModel>& model, const physics::draco::Layout& layout,
                         const Eigen::VectorXd& q0, ctrl::FloatingBaseState& st) {
  try {
    const auto cmodel = physics::make_control_model(library, model, physics::draco::control_model_options(*model, layout));
    cmodel->set_state(physics::draco::standing_root_pose(*model, q0, 0.0, layout), q0,
                      Eigen::VectorXd::Zero(6 + model->num_dofs));
    cmodel->update(st);
  } catch (const InputError& e) {
    refuse_control_model(urdf_path, library, e.what());
  } catch (const std::invalid_argument& e) {
    refuse_control_model(urdf_path, library, e.what());
  }
}

// [robot.joints], [robot.left_foot], [robot.right_foot], robot.torso_link, robot.armature_kgm2.
void read_layout(Config& c, physics::draco::LayoutSpec& l) {
  const KeyTable& t = draco_keys();
  for (int side : {physics::draco::kLeft, physics::draco::kRight}) {
    const std::string s = physics::draco::side_name(side);
    for (int role = 0; role < physics::draco::kLegJoints; ++role) {
      l.joints[side][role] = c.text(t, "robot.joints." + s + "_" + physics::draco::joint_roles()[role]);
    }
    physics::draco::FootSpec& f = l.feet[side];
    const std::string p = "robot." + s + "_foot.";
    f.link = c.text(t, p + "link");
    auto triple = [&](const std::string& key) -> std::optional<Eigen::Vector3d> {
      if (!c.has(key)) return std::nullopt;
      const std::vector<double> v = c.numbers(t, key);
      return Eigen::Vector3d(v[0], v[1], v[2]);
    };
    f.toe_m = triple(p + "toe_m");
    f.heel_m = triple(p + "heel_m");
    f.sole_normal = triple(p + "sole_normal");
    if (f.toe_m.has_value() != f.heel_m.has_value()) {
      c.fail(f.toe_m ? p + "heel_m" : p + "toe_m", "a point beside " + (f.toe_m ? p + "toe_m" : p + "heel_m") +
                                                      " (both or neither: the line foot's two ends)");
    }
    if (f.sole_normal && f.sole_normal->norm() < 1e-6) c.fail(p + "sole_normal", "a non-zero vector");
  }
  l.torso = c.text(t, "robot.torso_link");
  std::vector<double> a = c.numbers(t, "robot.armature_kgm2");
  if (a.size() == 1) a.assign(5, a[0]);
  if (a.size() != 5) c.fail("robot.armature_kgm2", "1 or 5 numbers (hip_yaw, hip_roll, hip_pitch, knee, ankle)");
  std::copy(a.begin(), a.end(), l.armature_kgm2.begin());
}

void read_sim_and_robot(Config& c, DracoSpec& s) {
  const KeyTable& t = draco_keys();
  s.dt_s = c.number(t, "sim.dt_s");
  s.duration_s = c.number(t, "sim.duration_s");
  s.gravity_mps2 = c.number(t, "sim.gravity_mps2");
  s.ground_friction = c.number(t, "sim.ground_friction");
  s.solver_iterations = static_cast<int>(c.integer(t, "sim.solver_iterations"));
  s.urdf_path = resolve_data_path(c, "robot.urdf", c.text(t, "robot.urdf"));
  s.knee_rad = c.number(t, "robot.knee_rad");
  if (c.has("robot.torso_height_m")) s.torso_height_m = c.number(t, "robot.torso_height_m");
  read_layout(c, s.layout_spec);
  s.repair_inertia = c.flag(t, "robot.repair_inertia");
  s.package_path = read_package_path(c, t);
  s.data_roots = mesh_data_roots(c);
  s.payload_link = c.text(t, "robot.payload_link", {.def = KeyDefault(s.layout_spec.torso)});
  s.payloads_kg = c.numbers(t, "robot.payloads_kg");  // distinct: each payload names a case folder
  s.control_model = c.text(t, "robot.control_model") == "dart" ? physics::ControlModelLibrary::Dart
                                                               : physics::ControlModelLibrary::Mujoco;
}

// [wbc]: weights and limits of the QP, KinWBC, task gains. WbcParams::validate checks the rest.
void read_wbc(Config& c, ctrl::WbcParams& w) {
  const KeyTable& t = draco_keys();
  w.dyn.qdd_weight = c.number(t, "wbc.qdd_weight");
  w.dyn.tangential_force_weight = c.number(t, "wbc.tangential_force_weight");
  w.dyn.normal_force_weight = c.number(t, "wbc.normal_force_weight");
  w.dyn.contact_acceleration_weight = c.number(t, "wbc.contact_acceleration_weight");
  w.dyn.friction_coefficient = c.number(t, "wbc.friction_coefficient");
  w.dyn.normal_force_max_N = c.number(t, "wbc.normal_force_max_N");
  w.dyn.torque_min_Nm = c.number(t, "wbc.torque_min_Nm");
  w.dyn.torque_max_Nm = c.number(t, "wbc.torque_max_Nm");
  if (!(w.dyn.torque_max_Nm > w.dyn.torque_min_Nm)) c.fail("wbc.torque_max_Nm", "a number > wbc.torque_min_Nm");
  w.dyn.eliminate_contact_accelerations = c.flag(t, "wbc.eliminate_contact_accelerations");
  w.kin.singular_value_threshold = c.number(t, "wbc.singular_value_threshold");
  w.q_des_integration = c.text(t, "wbc.q_des_integration") == "from_current" ? ctrl::QdesIntegration::FromCurrent
                                                                             : ctrl::QdesIntegration::FromPrevious;
  w.contact_consistent_base_feedback = c.flag(t, "wbc.contact_consistent_base_feedback");
  w.output_torque_limit_Nm = c.number(t, "wbc.output_torque_limit_Nm");
  w.com_gains.kp_per_s2 = c.number(t, "wbc.com_kp_per_s2");
  w.com_gains.kd_per_s = c.number(t, "wbc.com_kd_per_s");
  w.torso_gains.kp_per_s2 = c.number(t, "wbc.torso_kp_per_s2");
  w.torso_gains.kd_per_s = c.number(t, "wbc.torso_kd_per_s");
  w.torso_frame = "torso";
}

void read_disturbance(Config& c, DracoSpec& s) {
  const KeyTable& t = draco_keys();
  s.disturbance = enum_of(c, "disturbance.type",
                          {DracoDisturbance::kNone, DracoDisturbance::kSinePush, DracoDisturbance::kTorsoPitchImpulse});
  if (s.disturbance == DracoDisturbance::kSinePush) {
    s.push_amplitude_N = c.number(t, "disturbance.amplitude_N");  // > 0: loops to measure
    s.push_frequency_hz = c.number(t, "disturbance.frequency_hz", {.max = 0.1 / s.dt_s});
    s.push_start_s = c.number(t, "disturbance.start_s", {.max = s.duration_s});
    s.push_skip_cycles = static_cast<int>(c.integer(t, "disturbance.skip_cycles"));
  } else if (s.disturbance == DracoDisturbance::kTorsoPitchImpulse) {
    s.impulse_rad_s = c.number(t, "disturbance.impulse_rad_s");
    if (s.impulse_rad_s == 0.0) c.fail("disturbance.impulse_rad_s", "a non-zero impulse (rad s): the metrics measure its response");
    s.impulse_time_s = c.number(t, "disturbance.time_s", {.max = s.duration_s});
    s.impulse_width_s = c.number(t, "disturbance.width_s", {.min = s.dt_s, .max = s.duration_s});
    s.impulse_detrend_s = c.number(t, "disturbance.detrend_s");  // clipped to time_s
    s.impulse_reference = c.flag(t, "disturbance.reference_run");
  }
}

void read_fall_balance_output(Config& c, DracoSpec& s) {
  const KeyTable& t = draco_keys();
  s.fall_height_drop_m = c.number(t, "fall.height_drop_m");
  s.fall_tilt_deg = c.number(t, "fall.torso_tilt_deg");
  s.fall_foot_tilt_deg = c.number(t, "fall.foot_tilt_deg");
  s.fall_foot_lift_m = c.number(t, "fall.foot_lift_m");
  s.fall_foot_time_s = c.number(t, "fall.foot_time_s");
  s.balance_height_m = c.number(t, "balance.height_m");
  s.balance_slip_m = c.number(t, "balance.slip_m");
  s.balance_tilt_deg = c.number(t, "balance.foot_tilt_deg");
  s.contact_height_m = c.number(t, "balance.contact_height_m");
  s.write_timeseries = c.flag(t, "output.timeseries");
  s.timeseries_format = timeseries_format_from_name(c.text(t, "output.timeseries_format"));
  s.decimate = static_cast<int>(c.integer(t, "output.decimate"));
}

// The controllers run (cases.controllers), then every other [controller.*] table (a subset can be
// selected, and match_to may name a controller that is not run). Returns the names run.
std::vector<std::string> read_controllers(Config& c, DracoSpec& s) {
  const std::vector<std::string> names =
      c.texts(draco_keys(), "cases.controllers", {.def = KeyDefault(c.table_keys("controller"))});
  check_case_count(c, "robot.payloads_kg", names.size(), "cases.controllers", s.payloads_kg.size(), "robot.payloads_kg");
  std::vector<std::string> all = names;
  for (const std::string& n : c.table_keys("controller")) {
    if (std::find(all.begin(), all.end(), n) == all.end()) all.push_back(n);
  }
  for (const std::string& n : all) {
    c.check_name("controller." + n, n);  // it names the case folders
    s.controllers.push_back(read_controller(c, n));
  }
  return names;
}

// PD dampings synced to a PHD controller: zeta = beta/pi at the nominal joint inertias m_jj.
void match_dampings(Config& c, DracoSpec& s, const std::vector<std::string>& names, const LegValues& m_jj) {
  auto listed = [&](const std::string& n) { return std::find(names.begin(), names.end(), n) != names.end(); };
  for (DracoController& k : s.controllers) {
    if (k.match_to.empty() || !listed(k.name)) continue;
    const DracoController* t = nullptr;
    for (const auto& o : s.controllers) {
      if (o.name == k.match_to) t = &o;
    }
    const std::string key = "controller." + k.name + ".match_to";
    if (t == nullptr) c.fail(key, "the name of a controller listed in cases.controllers");
    if (k.match_by == MatchBy::kImpulseOvershoot) {
      if (s.disturbance != DracoDisturbance::kTorsoPitchImpulse) {
        c.fail("controller." + k.name + ".match_by", "\"inertia\" (\"impulse_overshoot\" needs disturbance.type = \"torso_pitch_impulse\")");
      }
      if (!listed(k.match_to)) c.fail(key, "a controller listed in cases.controllers (match_by = \"impulse_overshoot\" runs it first)");
    }
    if (k.acceleration == AccelerationLaw::kPd) {
      if (t->acceleration != AccelerationLaw::kPhd) c.fail(key, "a controller with acceleration = \"phd\" (its beta gives PD's kd)");
      k.acc_b_per_s.resize(5);
      for (int j = 0; j < 5; ++j) k.acc_b_per_s[j] = 2.0 * (t->acc_beta[j] / M_PI) * std::sqrt(k.acc_k_per_s2[j]);
    }
    if (k.low_level == LowLevelLaw::kPd) {
      if (t->low_level != LowLevelLaw::kPhd) c.fail(key, "a controller with low_level = \"phd\" (its beta gives PD's b)");
      k.ll_b_Nms_per_rad.resize(5);
      for (int j = 0; j < 5; ++j) {
        k.ll_b_Nms_per_rad[j] = 2.0 * (t->ll_beta[j] / M_PI) * std::sqrt(k.ll_k_Nm_per_rad[j] * m_jj[j]);
      }
    }
  }
}

// The controller's laws per DoF (slot: leg joint of each DoF).
void fill_laws(const DracoController& k, const std::vector<int>& slot, ctrl::WbcParams& p) {
  const int n = static_cast<int>(slot.size());
  p.acceleration_law = ctrl::JointLawParams{};
  p.torque_law = ctrl::JointLawParams{};
  if (k.acceleration == AccelerationLaw::kPd) {
    p.acceleration_law.type = ctrl::JointLawType::Pd;
    for (int d = 0; d < n; ++d) p.acceleration_law.pd.push_back({k.acc_k_per_s2[slot[d]], k.acc_b_per_s[slot[d]]});
  } else {
    p.acceleration_law.type = ctrl::JointLawType::Phd;
    for (int d = 0; d < n; ++d) {
      const int j = slot[d];
      p.acceleration_law.phd.push_back({k.acc_k_per_s2[j], k.acc_beta[j], k.acc_n_radps2[j], k.acc_d_radps[j]});
    }
  }
  if (k.low_level == LowLevelLaw::kPd) {
    p.torque_law.type = ctrl::JointLawType::Pd;
    for (int d = 0; d < n; ++d) p.torque_law.pd.push_back({k.ll_k_Nm_per_rad[slot[d]], k.ll_b_Nms_per_rad[slot[d]]});
  } else if (k.low_level == LowLevelLaw::kPhd) {
    p.torque_law.type = ctrl::JointLawType::Phd;
    for (int d = 0; d < n; ++d) {
      const int j = slot[d];
      p.torque_law.phd.push_back({k.ll_k_Nm_per_rad[j], k.ll_beta[j], k.ll_n_Nm[j], k.ll_d_radps[j]});
    }
  } else {
    p.torque_law.type = ctrl::JointLawType::MassDependentDamping;
    p.torque_law.mdd_zeta = k.ll_zeta;
    for (int d = 0; d < n; ++d) p.torque_law.pd.push_back({k.ll_k_Nm_per_rad[slot[d]], 0.0});
  }
}

// Cases: controllers x payloads, complete WbcParams each (validated here: bad weights are input errors).
void build_cases(Config& c, DracoSpec& s, const std::vector<std::string>& names, const std::vector<int>& slot) {
  for (const DracoController& k : s.controllers) {
    if (std::find(names.begin(), names.end(), k.name) == names.end()) continue;
    ctrl::WbcParams p = s.wbc_base;
    fill_laws(k, slot, p);
    try {
      p.validate(static_cast<int>(slot.size()));
    } catch (const std::invalid_argument& e) {
      fail_wbc(c, k.name, e.what());
    }
    for (double m : s.payloads_kg) {
      DracoCase dc;
      dc.controller = k.name;
      dc.name = k.name + "_p" + exact_label(m) + "kg";
      dc.payload_kg = m;
      dc.wbc = p;
      s.cases.push_back(std::move(dc));
    }
  }
}

int dof_of_joint(Config& c, const physics::RobotModel& model, const std::string& key, const std::string& name) {
  for (int d = 0; d < model.num_dofs; ++d) {
    if (model.joints[model.dof_joints[d]].name == name) return d;
  }
  c.fail(key, "an actuated joint of " + model.source_path + " (no joint '" + name + "')");
}

}  // namespace

std::vector<int> leg_slot_of_dof(const physics::RobotModel& model, const physics::draco::Layout& layout) {
  return physics::draco::role_of_dof(model, layout);
}

physics::UrdfLoadOptions draco_urdf_options(const DracoSpec& spec) {
  physics::UrdfLoadOptions opt;
  opt.load_meshes = false;
  opt.repair_inertia = spec.repair_inertia;
  opt.repair_key = "robot.repair_inertia";
  opt.package_path = spec.package_path;
  opt.data_roots = spec.data_roots;
  return opt;
}

DracoSpec read_draco_spec(Config& c) {
  DracoSpec s;
  read_sim_and_robot(c, s);
  physics::UrdfLoadOptions opt = draco_urdf_options(s);
  opt.validate_meshes = true;  // meshes parsed once and dropped, as the snapshot reads them: no run that its snapshot refuses
  const auto model = std::make_shared<const physics::RobotModel>(physics::load_urdf(s.urdf_path, opt));
  s.layout = physics::draco::resolve_layout(*model, s.layout_spec);
  if (model->link_index(s.payload_link) < 0) {
    c.fail("robot.payload_link", "a link of " + s.urdf_path + " (no link '" + s.payload_link + "')");
  }
  read_wbc(c, s.wbc_base);
  read_disturbance(c, s);
  read_fall_balance_output(c, s);
  const std::vector<std::string> names = read_controllers(c, s);
  if (s.torso_height_m) s.knee_rad = physics::draco::knee_for_torso_height(*model, *s.torso_height_m, s.layout);
  const Eigen::VectorXd q0 = physics::draco::nominal_joint_positions(*model, s.knee_rad, s.layout);
  ctrl::FloatingBaseState st;
  build_control_model(s.urdf_path, s.control_model, model, s.layout, q0, st);
  const std::vector<int> slot = leg_slot_of_dof(*model, s.layout);
  LegValues m_jj(5, 0.0);
  for (int d = 0; d < model->num_dofs; ++d) m_jj[slot[d]] = st.M(6 + d, 6 + d);  // legs are symmetric
  match_dampings(c, s, names, m_jj);
  build_cases(c, s, names, slot);
  return s;
}

AnalysisJoints read_analysis(Config& c, const physics::RobotModel& model, const physics::draco::Layout& layout) {
  const KeyTable& t = draco_keys();
  using physics::draco::kLeft, physics::draco::kRight;
  const auto& j = layout.joints;
  const std::vector<std::string> loops{j[kLeft][4], j[kRight][4], j[kLeft][3], j[kRight][3],
                                       j[kLeft][2], j[kRight][2], j[kLeft][1], j[kRight][1]};
  AnalysisJoints a;
  a.loop_names = c.texts(t, "analysis.loop_joints", {.def = KeyDefault(loops)});
  for (const std::string& n : a.loop_names) a.loop_dofs.push_back(dof_of_joint(c, model, "analysis.loop_joints", n));
  a.hip_name = c.text(t, "analysis.hip_pitch_joint", {.def = KeyDefault(j[kLeft][2])});
  a.hip_dof = dof_of_joint(c, model, "analysis.hip_pitch_joint", a.hip_name);
  a.knee_name = c.text(t, "analysis.knee_joint", {.def = KeyDefault(j[kLeft][3])});
  a.knee_dof = dof_of_joint(c, model, "analysis.knee_joint", a.knee_name);
  return a;
}

DracoPlants load_plants(const DracoSpec& spec, const std::shared_ptr<const physics::RobotModel>& nominal) {
  DracoPlants plants;
  for (double m : spec.payloads_kg) {
    if (plants.count(m)) continue;
    if (m == 0.0) {
      plants[m] = nominal;
      continue;
    }
    physics::UrdfLoadOptions opt = draco_urdf_options(spec);
    const int li = nominal->link_index(spec.payload_link);
    opt.link_mass_kg[spec.payload_link] = nominal->links[li].inertial.mass_kg + m;
    plants[m] = std::make_shared<const physics::RobotModel>(physics::load_urdf(spec.urdf_path, opt));
  }
  return plants;
}

DracoCase with_damping_scale(const DracoCase& dc, double s) {
  DracoCase out = dc;
  if (out.wbc.acceleration_law.type == ctrl::JointLawType::Pd) {
    for (auto& p : out.wbc.acceleration_law.pd) p.b_Nms_per_rad *= s;
  }
  if (out.wbc.torque_law.type == ctrl::JointLawType::Pd) {
    for (auto& p : out.wbc.torque_law.pd) p.b_Nms_per_rad *= s;
  }
  return out;
}

}  // namespace phd::exp
