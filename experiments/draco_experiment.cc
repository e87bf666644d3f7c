#include "experiments/draco_experiment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>

#include "experiments/analysis.h"
#include "experiments/csv_stream.h"
#include "experiments/draco_media.h"
#include "experiments/output.h"
#include "experiments/parallel.h"
#include "experiments/resources.h"
#include "physics/control_model.h"
#include "physics/draco_robot.h"
#include "physics/errors.h"
#include "physics/world.h"

namespace phd::exp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRadToDeg = 180.0 / M_PI;
const std::vector<std::string> kLegSuffixes{"hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle"};

// [5] per leg joint, or [1] broadcast to all five; each entry in [lo, hi].
LegValues read_leg(Config& c, const std::string& key, const LegValues& def, double lo, double hi) {
  LegValues v = c.get_doubles(key, def);
  if (v.size() == 1) v.assign(5, v[0]);
  if (v.size() != 5) c.fail(key, "1 or 5 numbers (hip_yaw, hip_roll, hip_pitch, knee, ankle)");
  for (double x : v) {
    if (!(x >= lo && x <= hi)) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "numbers in [%g, %g]", lo, hi);
      c.fail(key, buf);
    }
  }
  return v;
}

DracoController read_controller(Config& c, const std::string& name) {
  const std::string p = "controller." + name;
  if (!c.has(p)) c.fail(p, "a [" + p + "] table for the controller listed in cases.controllers");
  DracoController s;
  s.name = name;
  s.acceleration = c.get_choice(p + ".acceleration", {"pd", "phd"}, std::string("pd"));
  s.acc_k_per_s2 = read_leg(c, p + ".acc_k_per_s2", {100.0}, 0.0, 1e6);
  if (s.acceleration == "pd") {
    if (!c.has(p + ".match_to")) s.acc_b_per_s = read_leg(c, p + ".acc_b_per_s", {20.0}, 0.0, 1e5);
  } else {
    s.acc_beta = read_leg(c, p + ".acc_beta", {0.6}, 0.0, 0.999);
    s.acc_n_radps2 = read_leg(c, p + ".acc_n_radps2", {0.0}, 0.0, 1e6);
    s.acc_d_radps = read_leg(c, p + ".acc_d_radps", {0.01}, 0.0, 1e3);
  }
  s.low_level = c.get_choice(p + ".low_level", {"pd", "phd", "mass_dependent"}, std::string("pd"));
  s.ll_k_Nm_per_rad = read_leg(c, p + ".ll_k_Nm_per_rad", {100.0, 100.0, 100.0, 100.0, 20.0}, 0.0, 1e5);
  if (s.low_level == "pd") {
    if (!c.has(p + ".match_to")) s.ll_b_Nms_per_rad = read_leg(c, p + ".ll_b_Nms_per_rad", {10.0, 10.0, 10.0, 10.0, 1.0}, 0.0, 1e4);
  } else if (s.low_level == "phd") {
    s.ll_beta = read_leg(c, p + ".ll_beta", {0.6}, 0.0, 0.999);
    s.ll_n_Nm = read_leg(c, p + ".ll_n_Nm", {0.0}, 0.0, 1e4);
    s.ll_d_radps = read_leg(c, p + ".ll_d_radps", {0.01}, 0.0, 1e3);
  } else {
    s.ll_zeta = c.get_double_in(p + ".ll_zeta", 0.2, 1e-3, 10.0);
    for (double k : s.ll_k_Nm_per_rad) {
      if (!(k > 0.0)) c.fail(p + ".ll_k_Nm_per_rad", "numbers > 0 for mass_dependent (K positive definite)");
    }
  }
  if (c.has(p + ".match_to")) {
    s.match_to = c.get_string(p + ".match_to");
    s.match_by = c.get_choice(p + ".match_by", {"inertia", "impulse_overshoot"}, std::string("inertia"));
    if (s.acceleration != "pd" && s.low_level != "pd") {
      c.fail(p + ".match_to", "no match_to: it syncs PD dampings and this controller has no PD level");
    }
  }
  return s;
}

// Index 0..4 of a DoF within its leg (hip_yaw ... ankle), from its joint name.
std::vector<int> leg_slot_of_dof(const physics::RobotModel& model) {
  std::vector<int> slot(model.num_dofs, -1);
  for (int d = 0; d < model.num_dofs; ++d) {
    const std::string& name = model.joints[model.dof_joints[d]].name;
    for (int k = 0; k < 5; ++k) {
      for (const char* side : {"l_", "r_"}) {
        if (name == side + kLegSuffixes[k]) slot[d] = k;
      }
    }
    if (slot[d] < 0) throw InputError(model.source_path + ": joint '" + name + "' is not a DRACO leg joint");
  }
  return slot;
}

int dof_of_joint(Config& c, const physics::RobotModel& model, const std::string& key, const std::string& name) {
  for (int d = 0; d < model.num_dofs; ++d) {
    if (model.joints[model.dof_joints[d]].name == name) return d;
  }
  c.fail(key, "an actuated joint of " + model.source_path + " (no joint '" + name + "')");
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

// The WBC's model of the robot, updated at q0 into st. This is where a URDF first meets MuJoCo or DART:
// what they refuse (a message about the MJCF generated from the URDF, over several lines) is the user's
// URDF's fault, so it is rephrased as one line naming that file.
void build_control_model(const std::string& urdf_path, physics::ControlModelLibrary library,
                         const std::shared_ptr<const physics::RobotModel>& model, const Eigen::VectorXd& q0,
                         ctrl::FloatingBaseState& st) {
  auto refuse = [&](const std::string& why) {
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
  };
  try {
    const auto cmodel = physics::make_control_model(library, model, physics::draco::control_model_options(*model));
    cmodel->set_state(physics::draco::standing_root_pose(*model, q0), q0, Eigen::VectorXd::Zero(6 + model->num_dofs));
    cmodel->update(st);
  } catch (const InputError& e) {
    refuse(e.what());
  } catch (const std::invalid_argument& e) {
    refuse(e.what());
  }
}

}  // namespace

DracoSpec read_draco_spec(Config& c) {
  DracoSpec s;
  s.dt_s = c.get_double_in("sim.dt_s", 1e-3, 1e-4, 5e-3);
  s.duration_s = c.get_double_in("sim.duration_s", 30.0, 1e-2, 3600.0);
  s.gravity_mps2 = c.get_double_in("sim.gravity_mps2", 9.81, 0.0, 100.0);
  s.ground_friction = c.get_double_in("sim.ground_friction", 0.7, 0.0, 10.0);
  s.solver_iterations = static_cast<int>(c.get_int_in("sim.solver_iterations", 10, 1, 1000));

  s.urdf_path = resolve_data_path(c, "robot.urdf", c.get_string("robot.urdf", std::string(physics::draco::kUrdfPath)));
  s.payload_link = c.get_string("robot.payload_link", std::string("torso"));
  s.knee_rad = c.get_double_in("robot.knee_rad", physics::draco::kNominalKnee_rad, 0.2, 2.1);
  // kg of extra mass on robot.payload_link (0: nominal); distinct: each payload names a case folder.
  s.payloads_kg = c.get_doubles_in("robot.payloads_kg", std::vector<double>{0.0}, 0.0, 200.0, 1, true);
  s.control_model = c.get_choice("robot.control_model", {"mujoco", "dart"}, "mujoco") == "dart"
                        ? physics::ControlModelLibrary::Dart
                        : physics::ControlModelLibrary::Mujoco;
  const auto model = physics::draco::load(s.urdf_path, false);
  if (model->link_index(s.payload_link) < 0) {
    c.fail("robot.payload_link", "a link of " + s.urdf_path + " (no link '" + s.payload_link + "')");
  }

  // [wbc]: weights and limits of the QP, KinWBC, task gains. Weights are checked by WbcParams::validate.
  ctrl::WbcParams& w = s.wbc_base;
  // QP weights > 0 (convexity) within 12 decades of each other; WbcParams::validate checks the rest.
  w.dyn.qdd_weight = c.get_double_in("wbc.qdd_weight", 100.0, 1e-6, 1e6);
  w.dyn.tangential_force_weight = c.get_double_in("wbc.tangential_force_weight", 1.0, 1e-6, 1e6);
  w.dyn.normal_force_weight = c.get_double_in("wbc.normal_force_weight", 0.01, 1e-6, 1e6);
  w.dyn.contact_acceleration_weight = c.get_double_in("wbc.contact_acceleration_weight", 1000.0, 1e-6, 1e6);
  w.dyn.friction_coefficient = c.get_double_in("wbc.friction_coefficient", 0.5, 1e-3, 10.0);
  w.dyn.normal_force_max_N = c.get_double_in("wbc.normal_force_max_N", 500.0, 1.0, 1e5);
  w.dyn.torque_min_Nm = c.get_double_in("wbc.torque_min_Nm", -100.0, -1e4, 1e4);
  w.dyn.torque_max_Nm = c.get_double_in("wbc.torque_max_Nm", 100.0, -1e4, 1e4);
  if (!(w.dyn.torque_max_Nm > w.dyn.torque_min_Nm)) c.fail("wbc.torque_max_Nm", "a number > wbc.torque_min_Nm");
  w.dyn.eliminate_contact_accelerations = c.get_bool("wbc.eliminate_contact_accelerations", true);
  w.kin.singular_value_threshold = c.get_double_in("wbc.singular_value_threshold", 1e-4, 0.0, 1.0);
  const std::string integ = c.get_choice("wbc.q_des_integration", {"from_current", "from_previous"}, std::string("from_current"));
  w.q_des_integration = integ == "from_current" ? ctrl::QdesIntegration::FromCurrent : ctrl::QdesIntegration::FromPrevious;
  w.contact_consistent_base_feedback = c.get_bool("wbc.contact_consistent_base_feedback", true);
  w.output_torque_limit_Nm = c.get_double_in("wbc.output_torque_limit_Nm", 150.0, 1e-3, 1e4);
  w.com_gains.kp_per_s2 = c.get_double_in("wbc.com_kp_per_s2", 0.0, 0.0, 1e6);
  w.com_gains.kd_per_s = c.get_double_in("wbc.com_kd_per_s", 0.0, 0.0, 1e4);
  w.torso_gains.kp_per_s2 = c.get_double_in("wbc.torso_kp_per_s2", 0.0, 0.0, 1e6);
  w.torso_gains.kd_per_s = c.get_double_in("wbc.torso_kd_per_s", 0.0, 0.0, 1e4);
  w.torso_frame = "torso";

  s.disturbance = c.get_choice("disturbance.type", {"none", "sine_push", "torso_pitch_impulse"}, std::string("none"));
  if (s.disturbance == "sine_push") {
    s.push_amplitude_N = c.get_double_in("disturbance.amplitude_N", 40.0, 1e-3, 1e4);  // > 0: loops to measure
    s.push_frequency_hz = c.get_double_in("disturbance.frequency_hz", 1.0, 0.01, 0.1 / s.dt_s);
    s.push_start_s = c.get_double_in("disturbance.start_s", 1.0, 0.0, s.duration_s);
    s.push_skip_cycles = static_cast<int>(c.get_int_in("disturbance.skip_cycles", 2, 0, 1000000));
  } else if (s.disturbance == "torso_pitch_impulse") {
    s.impulse_rad_s = c.get_double_in("disturbance.impulse_rad_s", 0.005, -1.0, 1.0);
    if (s.impulse_rad_s == 0.0) c.fail("disturbance.impulse_rad_s", "a non-zero impulse (rad s): the metrics measure its response");
    s.impulse_time_s = c.get_double_in("disturbance.time_s", 1.0, 0.0, s.duration_s);
    s.impulse_width_s = c.get_double_in("disturbance.width_s", 0.05, s.dt_s, s.duration_s);
    s.impulse_detrend_s = c.get_double_in("disturbance.detrend_s", 0.5, 0.0, 3600.0);  // clipped to time_s
    s.impulse_reference = c.get_bool("disturbance.reference_run", true);
  }

  s.fall_height_drop_m = c.get_double_in("fall.height_drop_m", 0.15, 1e-3, 1.0);
  s.fall_tilt_deg = c.get_double_in("fall.torso_tilt_deg", 30.0, 0.1, 90.0);
  s.fall_foot_tilt_deg = c.get_double_in("fall.foot_tilt_deg", 15.0, 0.1, 90.0);
  s.fall_foot_lift_m = c.get_double_in("fall.foot_lift_m", 0.03, 1e-3, 1.0);
  s.fall_foot_time_s = c.get_double_in("fall.foot_time_s", 0.2, 0.0, 10.0);
  s.balance_height_m = c.get_double_in("balance.height_m", 0.03, 0.0, 1.0);
  s.balance_slip_m = c.get_double_in("balance.slip_m", 0.01, 0.0, 1.0);
  s.balance_tilt_deg = c.get_double_in("balance.foot_tilt_deg", 2.0, 0.0, 90.0);
  s.contact_height_m = c.get_double_in("balance.contact_height_m", 0.005, 1e-4, 0.1);
  s.write_timeseries = c.get_bool("output.timeseries", true);
  s.decimate = static_cast<int>(c.get_int_in("output.decimate", 10, 1, 1000000));

  // Controllers; PD dampings synced to a PHD controller (see the header).
  std::vector<std::string> names = c.get_strings("cases.controllers", c.table_keys("controller"));
  if (names.empty()) c.fail("cases.controllers", "at least one controller");
  for (size_t a = 0; a < names.size(); ++a) {
    for (size_t b = 0; b < a; ++b) {
      if (names[a] == names[b]) c.fail("cases.controllers", "distinct names ('" + names[a] + "' twice)");
    }
  }
  check_case_count(c, "robot.payloads_kg", names.size(), "cases.controllers", s.payloads_kg.size(), "robot.payloads_kg");
  // Every [controller.*] table is read (a subset can be selected with cases.controllers, and match_to
  // may name a controller that is not run); the listed ones first, in their order.
  std::vector<std::string> all = names;
  for (const std::string& n : c.table_keys("controller")) {
    if (std::find(all.begin(), all.end(), n) == all.end()) all.push_back(n);
  }
  for (const std::string& n : all) {
    c.check_name("controller." + n, n);  // it names the case folders
    s.controllers.push_back(read_controller(c, n));
  }
  const Eigen::VectorXd q0 = physics::draco::nominal_joint_positions(*model, s.knee_rad);
  ctrl::FloatingBaseState st;
  build_control_model(s.urdf_path, s.control_model, model, q0, st);
  const std::vector<int> slot = leg_slot_of_dof(*model);
  LegValues m_jj(5, 0.0);
  for (int d = 0; d < model->num_dofs; ++d) m_jj[slot[d]] = st.M(6 + d, 6 + d);  // legs are symmetric
  for (DracoController& k : s.controllers) {
    if (k.match_to.empty() || std::find(names.begin(), names.end(), k.name) == names.end()) continue;
    const DracoController* t = nullptr;
    for (const auto& o : s.controllers) {
      if (o.name == k.match_to) t = &o;
    }
    const std::string key = "controller." + k.name + ".match_to";
    if (t == nullptr) c.fail(key, "the name of a controller listed in cases.controllers");
    if (k.match_by == "impulse_overshoot") {
      if (s.disturbance != "torso_pitch_impulse") {
        c.fail("controller." + k.name + ".match_by", "\"inertia\" (\"impulse_overshoot\" needs disturbance.type = \"torso_pitch_impulse\")");
      }
      if (std::find(names.begin(), names.end(), k.match_to) == names.end()) {
        c.fail(key, "a controller listed in cases.controllers (match_by = \"impulse_overshoot\" runs it first)");
      }
    }
    if (k.acceleration == "pd") {
      if (t->acceleration != "phd") c.fail(key, "a controller with acceleration = \"phd\" (its beta gives PD's kd)");
      k.acc_b_per_s.resize(5);
      for (int j = 0; j < 5; ++j) k.acc_b_per_s[j] = 2.0 * (t->acc_beta[j] / M_PI) * std::sqrt(k.acc_k_per_s2[j]);
    }
    if (k.low_level == "pd") {
      if (t->low_level != "phd") c.fail(key, "a controller with low_level = \"phd\" (its beta gives PD's b)");
      k.ll_b_Nms_per_rad.resize(5);
      for (int j = 0; j < 5; ++j) {
        k.ll_b_Nms_per_rad[j] = 2.0 * (t->ll_beta[j] / M_PI) * std::sqrt(k.ll_k_Nm_per_rad[j] * m_jj[j]);
      }
    }
  }

  // Cases: controllers x payloads, complete WbcParams each (validated here: bad weights are input errors).
  const int n = model->num_dofs;
  for (const DracoController& k : s.controllers) {
    if (std::find(names.begin(), names.end(), k.name) == names.end()) continue;
    ctrl::WbcParams p = s.wbc_base;
    p.acceleration_law = ctrl::JointLawParams{};
    p.torque_law = ctrl::JointLawParams{};
    if (k.acceleration == "pd") {
      p.acceleration_law.type = ctrl::JointLawType::Pd;
      for (int d = 0; d < n; ++d) p.acceleration_law.pd.push_back({k.acc_k_per_s2[slot[d]], k.acc_b_per_s[slot[d]]});
    } else {
      p.acceleration_law.type = ctrl::JointLawType::Phd;
      for (int d = 0; d < n; ++d) {
        const int j = slot[d];
        p.acceleration_law.phd.push_back({k.acc_k_per_s2[j], k.acc_beta[j], k.acc_n_radps2[j], k.acc_d_radps[j]});
      }
    }
    if (k.low_level == "pd") {
      p.torque_law.type = ctrl::JointLawType::Pd;
      for (int d = 0; d < n; ++d) p.torque_law.pd.push_back({k.ll_k_Nm_per_rad[slot[d]], k.ll_b_Nms_per_rad[slot[d]]});
    } else if (k.low_level == "phd") {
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
    try {
      p.validate(n);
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
  return s;
}

namespace {

// Analysis joints, read after the spec (they need the model).
struct AnalysisJoints {
  std::vector<std::string> loop_names;
  std::vector<int> loop_dofs;
  std::string hip_name, knee_name;
  int hip_dof = -1, knee_dof = -1;
};

AnalysisJoints read_analysis(Config& c, const physics::RobotModel& model) {
  AnalysisJoints a;
  a.loop_names = c.get_strings("analysis.loop_joints",
                               std::vector<std::string>{"l_ankle", "r_ankle", "l_knee", "r_knee", "l_hip_pitch",
                                                        "r_hip_pitch", "l_hip_roll", "r_hip_roll"});
  for (const std::string& j : a.loop_names) a.loop_dofs.push_back(dof_of_joint(c, model, "analysis.loop_joints", j));
  a.hip_name = c.get_string("analysis.hip_pitch_joint", std::string("l_hip_pitch"));
  a.hip_dof = dof_of_joint(c, model, "analysis.hip_pitch_joint", a.hip_name);
  a.knee_name = c.get_string("analysis.knee_joint", std::string("l_knee"));
  a.knee_dof = dof_of_joint(c, model, "analysis.knee_joint", a.knee_name);
  return a;
}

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
  DracoNeeds(const DracoSpec& spec, const AnalysisJoints& aj, int n) : q(n, false), loop(n, false) {
    if (spec.disturbance == "torso_pitch_impulse") q[aj.hip_dof] = q[aj.knee_dof] = true;
    if (spec.disturbance == "sine_push") {
      for (int d : aj.loop_dofs) loop[d] = true;
    }
  }
  int q_dofs() const { return static_cast<int>(std::count(q.begin(), q.end(), true)); }
  int loop_dofs() const { return static_cast<int>(std::count(loop.begin(), loop.end(), true)); }
};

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

double tilt_deg(const Eigen::Matrix3d& R) { return std::acos(std::clamp(R(2, 2), -1.0, 1.0)) * kRadToDeg; }

CaseResult simulate_case(const DracoSpec& spec, const DracoCase& dc, std::shared_ptr<const physics::RobotModel> plant,
                         std::shared_ptr<const physics::RobotModel> nominal, const DracoNeeds& needs, Progress& progress,
                         double progress_lo, double progress_hi, const OutputDir* csv_out,
                         const std::vector<std::int64_t>* pose_ticks = nullptr) {
  const int n = nominal->num_dofs;
  const std::int64_t steps = std::llround(spec.duration_s / spec.dt_s);
  physics::WorldOptions wo;
  wo.dt_s = spec.dt_s;
  wo.gravity_mps2 = Eigen::Vector3d(0.0, 0.0, -spec.gravity_mps2);
  wo.solver_iterations = spec.solver_iterations;
  wo.ground_plane = true;
  wo.ground_friction = spec.ground_friction;
  physics::World world(wo);
  const Eigen::VectorXd q0 = physics::draco::nominal_joint_positions(*nominal, spec.knee_rad);
  const Eigen::Isometry3d root0 = physics::draco::standing_root_pose(*nominal, q0);
  const int body = world.add_body(plant, physics::draco::body_options(*plant, root0));
  world.set_joint_state(body, q0, Eigen::VectorXd::Zero(n));
  const int torso_link = plant->link_index("torso");
  const int lfoot = plant->link_index("l_foot"), rfoot = plant->link_index("r_foot");

  physics::ControlModelOptions mo = physics::draco::control_model_options(*nominal);
  mo.gravity_mps2 = wo.gravity_mps2;
  const auto cmodel = physics::make_control_model(spec.control_model, nominal, mo);  // nominal: payload unknown
  ctrl::WholeBodyController wbc(dc.wbc, n);
  ctrl::FloatingBaseState st;
  cmodel->set_state_from_world(world, body);
  cmodel->update(st);

  int torso_frame = -1, lf_frame = -1, rf_frame = -1;
  for (size_t f = 0; f < st.frames.size(); ++f) {
    if (st.frames[f].name == "torso") torso_frame = static_cast<int>(f);
    if (st.frames[f].name == "left_foot") lf_frame = static_cast<int>(f);
    if (st.frames[f].name == "right_foot") rf_frame = static_cast<int>(f);
  }
  const int k_contacts = static_cast<int>(st.contacts.size());
  ctrl::WbcReferences refs;
  refs.com_position_m = st.com_world_m;
  const Eigen::Quaterniond torso_q0(st.frames[torso_frame].world_from_frame.linear());
  refs.torso_orientation = torso_q0;
  refs.posture_rad = q0;

  CaseResult r;
  r.torso_z0 = st.frames[torso_frame].world_from_frame.translation().z();
  r.com_z_target = refs.com_position_m.z();
  r.q.assign(n, std::vector<double>());
  r.dq.assign(n, std::vector<double>());
  r.tau_ll.assign(n, std::vector<double>());
  for (int d = 0; d < n; ++d) {
    if (needs.q[d]) r.q[d].resize(static_cast<std::size_t>(steps));
    if (needs.loop[d]) r.dq[d].resize(static_cast<std::size_t>(steps));
    if (needs.loop[d]) r.tau_ll[d].resize(static_cast<std::size_t>(steps));
  }
  r.solve_time_us.reserve(static_cast<std::size_t>(steps));
  r.poses.dt_s = spec.dt_s;
  if (pose_ticks) r.poses.start(*pose_ticks, n);

  // CSV columns.
  std::vector<std::string> col_names;
  auto col = [&](const std::string& name) {
    col_names.push_back(name);
    return static_cast<int>(col_names.size()) - 1;
  };
  const int c_t = col("t_s");
  const int c_base = col("base_x_m");
  col("base_y_m"); col("base_z_m"); col("base_qw"); col("base_qx"); col("base_qy"); col("base_qz");
  const int c_com = col("com_x_m");
  col("com_y_m"); col("com_z_m");
  const int c_pitch_ref = col("torso_pitch_ref_rad");
  const int c_push = col("push_force_z_N");
  const int c_joint = static_cast<int>(col_names.size());
  for (int d = 0; d < n; ++d) {
    const std::string& jn = nominal->joints[nominal->dof_joints[d]].name;
    for (const char* what : {"q_rad", "q_des_rad", "tau_act_Nm", "tau_ll_Nm", "tau_wbc_Nm"}) col(jn + "_" + what);
  }
  const int c_force = static_cast<int>(col_names.size());
  for (int p = 0; p < k_contacts; ++p) {
    for (const char* a : {"fx_N", "fy_N", "fz_N"}) col("qp_" + st.contacts[p].name + "_" + a);
  }
  const int c_bullet = col("sim_left_foot_fz_N");
  col("sim_right_foot_fz_N");
  const int c_qp = col("qp_status");
  col("qp_iterations"); col("qp_failures_total");
  const int c_slip = col("foot_slip_m");
  col("left_foot_tilt_deg"); col("right_foot_tilt_deg");
  std::unique_ptr<CsvStream> csv;
  if (csv_out) csv = open_csv_stream(*csv_out, dc.name + "/timeseries.csv", col_names);
  std::vector<double> row(col_names.size());

  std::vector<Eigen::Vector2d> anchor(k_contacts);
  std::vector<bool> anchored(k_contacts, false);
  double foot_fault_s[2] = {0.0, 0.0};
  Eigen::VectorXd tau(n), qd(n);
  const double period_s = 1.0 / spec.push_frequency_hz;
  const std::string where = "case '" + dc.name + "'";

  std::int64_t i = 0;
  for (; i < steps; ++i) {
    const double t = static_cast<double>(i) * spec.dt_s;
    try {
      world.check_state(body);
    } catch (const SimulationError& e) {
      throw SimulationError(where + ": " + e.what());
    }
    cmodel->set_state_from_world(world, body);
    cmodel->set_time(t);
    cmodel->update(st);

    // Disturbances.
    double pitch_ref = 0.0, push = 0.0;
    if (spec.disturbance == "torso_pitch_impulse" && t >= spec.impulse_time_s &&
        t < spec.impulse_time_s + spec.impulse_width_s) {
      pitch_ref = spec.impulse_rad_s / spec.impulse_width_s;
    }
    refs.torso_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(pitch_ref, Eigen::Vector3d::UnitY())) * torso_q0;
    if (spec.disturbance == "sine_push" && t >= spec.push_start_s) {
      push = spec.push_amplitude_N * std::sin(2.0 * M_PI * (t - spec.push_start_s) / period_s);
    }

    if (pose_ticks) r.poses.push(i, st.world_from_base, st.q_joints, world.center_of_mass(body), push);  // true COM

    const ctrl::WbcOutput& out = wbc.update(st, refs);
    for (int d = 0; d < n; ++d) {
      if (!std::isfinite(out.tau_act_Nm[d])) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "%s: controller torque not finite at t = %.3f s, joint '%s'", where.c_str(), t,
                      nominal->joints[nominal->dof_joints[d]].name.c_str());
        throw SimulationError(buf);
      }
    }
    tau = out.tau_act_Nm;
    r.max_abs_tau_Nm = std::max(r.max_abs_tau_Nm, tau.cwiseAbs().maxCoeff());
    r.qp_failures = out.qp_failures_total;
    if (out.damping_failed) ++r.damping_failures;
    r.solve_time_us.push_back(out.qp_solve_time_s * 1e6);

    // Balance metrics.
    const Eigen::Isometry3d& Xt = st.frames[torso_frame].world_from_frame;
    const double torso_err = std::abs(Xt.translation().z() - r.torso_z0);
    r.max_torso_height_error_m = std::max(r.max_torso_height_error_m, torso_err);
    r.max_com_error_m = std::max(r.max_com_error_m, (st.com_world_m - refs.com_position_m).norm());
    const double torso_tilt = tilt_deg(Xt.linear());
    r.max_torso_tilt_deg = std::max(r.max_torso_tilt_deg, torso_tilt);
    double slip_now = 0.0;
    double foot_low[2] = {kInf, kInf};
    for (int p = 0; p < k_contacts; ++p) {
      const Eigen::Vector3d& x = st.contacts[p].position_world_m;
      const int foot = st.contacts[p].name.rfind("left", 0) == 0 ? 0 : 1;
      foot_low[foot] = std::min(foot_low[foot], x.z());
      if (x.z() < spec.contact_height_m) {
        if (!anchored[p]) {
          anchor[p] = x.head<2>();
          anchored[p] = true;
        }
        slip_now = std::max(slip_now, (x.head<2>() - anchor[p]).norm());
      } else {
        anchored[p] = false;
      }
    }
    r.max_foot_slip_m = std::max(r.max_foot_slip_m, slip_now);
    const double ftilt[2] = {tilt_deg(st.frames[lf_frame].world_from_frame.linear()),
                             tilt_deg(st.frames[rf_frame].world_from_frame.linear())};
    r.max_foot_tilt_deg = std::max({r.max_foot_tilt_deg, ftilt[0], ftilt[1]});

    // Recording.
    for (int d = 0; d < n; ++d) {
      if (needs.q[d]) r.q[d][i] = st.q_joints[d];
      if (needs.loop[d]) {
        r.dq[d][i] = out.q_des_rad[d] - st.q_joints[d];
        r.tau_ll[d][i] = out.tau_ll_spring_Nm[d] + out.tau_ll_damping_Nm[d];
      }
    }
    if (csv && i % spec.decimate == 0) {
      std::vector<double> lf(2, 0.0);
      for (const physics::ContactInfo& ci : world.contacts(body)) {
        if (ci.link == lfoot) lf[0] += ci.force_world_N.z();
        if (ci.link == rfoot) lf[1] += ci.force_world_N.z();
      }
      row[c_t] = t;
      const Eigen::Quaterniond bq(st.world_from_base.linear());
      const double base[7] = {st.world_from_base.translation().x(), st.world_from_base.translation().y(),
                              st.world_from_base.translation().z(), bq.w(), bq.x(), bq.y(), bq.z()};
      for (int k = 0; k < 7; ++k) row[c_base + k] = base[k];
      for (int k = 0; k < 3; ++k) row[c_com + k] = st.com_world_m[k];
      row[c_pitch_ref] = pitch_ref;
      row[c_push] = push;
      for (int d = 0; d < n; ++d) {
        row[c_joint + 5 * d + 0] = st.q_joints[d];
        row[c_joint + 5 * d + 1] = out.q_des_rad[d];
        row[c_joint + 5 * d + 2] = out.tau_act_Nm[d];
        row[c_joint + 5 * d + 3] = out.tau_ll_spring_Nm[d] + out.tau_ll_damping_Nm[d];
        row[c_joint + 5 * d + 4] = out.tau_wbc_Nm[d];
      }
      for (int p = 0; p < 3 * k_contacts; ++p) row[c_force + p] = out.contact_forces_N[p];
      row[c_bullet] = lf[0];
      row[c_bullet + 1] = lf[1];
      row[c_qp] = static_cast<double>(static_cast<int>(out.qp_status));
      row[c_qp + 1] = out.qp_iterations;
      row[c_qp + 2] = static_cast<double>(out.qp_failures_total);
      row[c_slip] = slip_now;
      row[c_slip + 1] = ftilt[0];
      row[c_slip + 2] = ftilt[1];
      csv->row(row.data());
    }

    // Fall detection: stop the case, report it.
    std::string reason;
    if (Xt.translation().z() < r.torso_z0 - spec.fall_height_drop_m) {
      reason = "torso height dropped by more than fall.height_drop_m";
    } else if (torso_tilt > spec.fall_tilt_deg) {
      reason = "torso tilt beyond fall.torso_tilt_deg";
    }
    for (int f = 0; f < 2 && reason.empty(); ++f) {
      const bool fault = ftilt[f] > spec.fall_foot_tilt_deg || foot_low[f] > spec.fall_foot_lift_m;
      foot_fault_s[f] = fault ? foot_fault_s[f] + spec.dt_s : 0.0;
      if (foot_fault_s[f] > spec.fall_foot_time_s) {
        reason = std::string(f == 0 ? "left" : "right") + " foot lifted or tilted beyond fall limits for longer than fall.foot_time_s";
      }
    }
    if (!reason.empty()) {
      r.fell = true;
      r.fall_time_s = t;
      r.fall_reason = reason;
      ++i;
      break;
    }

    world.set_joint_torques(body, tau);
    if (push != 0.0) {
      const Eigen::Vector3d com = world.center_of_mass(body);  // the true (plant) COM
      world.add_external_force(body, torso_link, Eigen::Vector3d(0.0, 0.0, push),
                               Eigen::Vector3d(com.x(), com.y(), Xt.translation().z()));
    }
    world.step();
    if ((i & 1023) == 0) {
      throw_if_interrupted();
      progress.update(progress_lo + (progress_hi - progress_lo) * static_cast<double>(i) / static_cast<double>(steps),
                      "case " + dc.name);
    }
  }
  r.steps = i;
  r.simulated_s = static_cast<double>(i) * spec.dt_s;
  for (auto* signals : {&r.q, &r.dq, &r.tau_ll}) {
    for (auto& v : *signals) {
      if (!v.empty()) v.resize(static_cast<std::size_t>(i));
    }
  }
  if (pose_ticks) r.poses.finish(i);
  if (csv) csv->close();
  return r;
}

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

// impulse_metrics of joint d about a baseline that continues the drift fitted (least squares line) over
// [t_impulse - detrend_s, t_impulse]: the creep of an unknown payload's slow sag is not the response.
// With a reference run (the same case without the impulse; deterministic, so identical up to the impulse),
// the response is q - q_ref (+ q(t0)) instead: what the impulse changed, whatever the robot did anyway.
ImpulseMetrics impulse_of(const DracoSpec& spec, const CaseResult& r, int d, double* slope_out = nullptr,
                          const CaseResult* ref = nullptr) {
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

// The case with its PD dampings (acceleration kd and low-level b) multiplied by s.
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
  j["per_leg_joint"] = kLegSuffixes;
  j["acceleration"] = {{"type", k.acceleration}, {"k_per_s2", leg_json(k.acc_k_per_s2)}};
  if (k.acceleration == "pd") {
    j["acceleration"]["kd_per_s"] = leg_json(k.acc_b_per_s);
  } else {
    j["acceleration"]["beta"] = leg_json(k.acc_beta);
    j["acceleration"]["n_radps2"] = leg_json(k.acc_n_radps2);
    j["acceleration"]["d_radps"] = leg_json(k.acc_d_radps);
  }
  j["low_level"] = {{"type", k.low_level}, {"k_Nm_per_rad", leg_json(k.ll_k_Nm_per_rad)}};
  if (k.low_level == "pd") {
    j["low_level"]["b_Nms_per_rad"] = leg_json(k.ll_b_Nms_per_rad);
  } else if (k.low_level == "phd") {
    j["low_level"]["beta"] = leg_json(k.ll_beta);
    j["low_level"]["n_Nm"] = leg_json(k.ll_n_Nm);
    j["low_level"]["d_radps"] = leg_json(k.ll_d_radps);
  } else {
    j["low_level"]["zeta"] = k.ll_zeta;
  }
  if (!k.match_to.empty()) {
    j["pd_damping_matched_to"] = k.match_to;
    j["pd_damping_match_by"] = k.match_by;
    j["pd_damping_scale"] = k.damping_scale;  // the dampings listed are the inertia match; times this scale
  }
  return j;
}

// Peak memory of a DRACO run [bytes] (an estimate): every case keeps its analysis signals and the QP
// solve times until the summary (the reference runs of an impulse too), plus the frame states.
std::uint64_t draco_memory_bytes(const DracoSpec& spec, const DracoNeeds& needs, std::size_t frames, int dofs) {
  const std::uint64_t steps = static_cast<std::uint64_t>(std::max<std::int64_t>(0, std::llround(spec.duration_s / spec.dt_s)));
  const std::uint64_t per_case = steps * (8 + 8 * static_cast<std::uint64_t>(needs.q_dofs()) +
                                          16 * static_cast<std::uint64_t>(needs.loop_dofs())) +
                                 frames * (sizeof(Eigen::Isometry3d) + 8 * static_cast<std::uint64_t>(dofs) + 32);
  const bool refs = spec.disturbance == "torso_pitch_impulse" && spec.impulse_reference;
  const std::uint64_t per_ref = refs ? steps * (8 + 8 * static_cast<std::uint64_t>(needs.q_dofs())) : 0;
  constexpr std::uint64_t kBase = 256ull << 20;  // the process, models (MuJoCo, DART), worlds, renderer
  return kBase + spec.cases.size() * (per_case + per_ref);
}

}  // namespace

void run_draco_experiment(RunContext& ctx) {
  Config& config = ctx.config;
  DracoSpec spec = read_draco_spec(config);
  const auto nominal = physics::draco::load(spec.urdf_path, false);
  const AnalysisJoints aj = read_analysis(config, *nominal);
  const MediaSpec media = read_media_spec(config, draco_media_defaults());
  config.check_unknown_keys();
  const bool record_poses = (ctx.out != nullptr && ctx.options.video) || ctx.options.snapshot_time_s.has_value();
  const DracoNeeds needs(spec, aj, nominal->num_dofs);
  // Meshes only when a scene is drawn, read before the run (a mesh that cannot be read is refused first).
  const auto drawn_model = record_poses ? physics::draco::load(spec.urdf_path, /*load_meshes=*/true) : nullptr;
  if (ctx.options.snapshot_time_s.has_value()) check_snapshot_time(*ctx.options.snapshot_time_s, spec.duration_s);
  // A snapshot alone (nothing written) needs the cases only up to its time; the frame is the one a full
  // run shows at that time. Not when a PD's damping is matched on the whole impulse response.
  DracoSpec run_spec = spec;
  bool matched = false;
  for (const DracoController& k : spec.controllers) matched = matched || k.match_by == "impulse_overshoot";
  if (ctx.options.snapshot_time_s.has_value() && ctx.out == nullptr && !matched) {
    run_spec.duration_s = std::min(spec.duration_s, *ctx.options.snapshot_time_s + 2.0 * spec.dt_s);
  }

  std::map<double, std::shared_ptr<const physics::RobotModel>> plants;
  for (double m : spec.payloads_kg) {
    if (plants.count(m)) continue;
    if (m == 0.0) {
      plants[m] = nominal;
      continue;
    }
    physics::UrdfLoadOptions opt;
    opt.load_meshes = false;
    const int li = nominal->link_index(spec.payload_link);
    opt.link_mass_kg[spec.payload_link] = nominal->links[li].inertial.mass_kg + m;
    plants[m] = std::make_shared<const physics::RobotModel>(physics::load_urdf(spec.urdf_path, opt));
  }
  ctx.input_checked();

  const OutputDir* csv_out = spec.write_timeseries ? ctx.out : nullptr;  // timeseries.csv, written while a case runs
  const std::vector<std::int64_t> pose_ticks = record_poses ? draco_frame_ticks(spec, media, ctx) : std::vector<std::int64_t>();
  const std::vector<std::int64_t>* poses = record_poses ? &pose_ticks : nullptr;
  check_memory(config.source(), draco_memory_bytes(spec, needs, pose_ticks.size(), nominal->num_dofs),
               available_memory_bytes(), spec.cases.size(), spec.duration_s, "shorten sim.duration_s or run fewer cases");
  const int nc = static_cast<int>(spec.cases.size());
  auto controller_of = [&](const DracoCase& dc) -> DracoController& {
    for (auto& k : spec.controllers) {
      if (k.name == dc.controller) return k;
    }
    throw std::logic_error("draco: case without controller");
  };
  // Fixed laws first; PD "impulse_overshoot" matches then search their damping scale on the first payload.
  // Every case owns its World, control model and controller, so independent cases run on several threads
  // (--jobs) with results identical to a serial run.
  std::vector<CaseResult> results(nc);
  std::vector<size_t> fixed;
  for (int ci = 0; ci < nc; ++ci) {
    if (controller_of(spec.cases[ci]).match_by != "impulse_overshoot") fixed.push_back(ci);
  }
  parallel_for(fixed, ctx.options.jobs, [&](size_t ci) {
    results[ci] = simulate_case(run_spec, spec.cases[ci], plants.at(spec.cases[ci].payload_kg), nominal, needs,
                                ctx.progress, static_cast<double>(ci) / nc, static_cast<double>(ci + 1) / nc, csv_out, poses);
  });
  for (int ci = 0; ci < nc; ++ci) {
    DracoController& k = controller_of(spec.cases[ci]);
    if (k.match_by != "impulse_overshoot") continue;
    if (spec.cases[ci].payload_kg == spec.payloads_kg.front()) {
      int target = -1;
      for (int cj = 0; cj < nc; ++cj) {
        if (spec.cases[cj].controller == k.match_to && spec.cases[cj].payload_kg == spec.payloads_kg.front()) target = cj;
      }
      if (target < 0) throw std::logic_error("draco: match target missing");
      const double want = impulse_of(spec, results[target], aj.hip_dof).overshoot;
      DracoSpec short_spec = spec;  // the search only needs the response to the impulse
      short_spec.duration_s = std::min(spec.duration_s, spec.impulse_time_s + 2.0);
      double lo = std::log(0.02), hi = std::log(5.0);  // overshoot falls as the damping scale grows
      for (int it = 0; it < 9; ++it) {
        const double mid = 0.5 * (lo + hi);
        const CaseResult tr = simulate_case(short_spec, with_damping_scale(spec.cases[ci], std::exp(mid)),
                                            plants[spec.cases[ci].payload_kg], nominal, needs, ctx.progress,
                                            static_cast<double>(ci) / nc, static_cast<double>(ci) / nc, nullptr);
        const double got = tr.fell ? kInf : impulse_of(short_spec, tr, aj.hip_dof).overshoot;
        (got > want ? lo : hi) = mid;
      }
      k.damping_scale = std::exp(0.5 * (lo + hi));
    }
  }
  for (int ci = 0; ci < nc; ++ci) {
    const DracoController& k = controller_of(spec.cases[ci]);
    if (k.match_by != "impulse_overshoot") continue;
    spec.cases[ci] = with_damping_scale(spec.cases[ci], k.damping_scale);
    results[ci] = simulate_case(spec, spec.cases[ci], plants[spec.cases[ci].payload_kg], nominal, needs, ctx.progress,
                                static_cast<double>(ci) / nc, static_cast<double>(ci + 1) / nc, csv_out, poses);
  }

  // Reference runs without the impulse (see impulse_of).
  std::vector<CaseResult> refs(spec.impulse_reference ? nc : 0);
  if (spec.disturbance == "torso_pitch_impulse" && spec.impulse_reference) {
    DracoSpec ref_spec = spec;
    ref_spec.impulse_rad_s = 0.0;
    std::vector<size_t> all(nc);
    for (int ci = 0; ci < nc; ++ci) all[ci] = ci;
    parallel_for(all, ctx.options.jobs, [&](size_t ci) {
      refs[ci] = simulate_case(ref_spec, spec.cases[ci], plants.at(spec.cases[ci].payload_kg), nominal, needs,
                               ctx.progress, static_cast<double>(ci) / nc, static_cast<double>(ci + 1) / nc, nullptr);
    });
  }

  nlohmann::json cases = nlohmann::json::array();
  std::vector<DracoCurves> curves(nc);  // for the figures
  for (int ci = 0; ci < nc; ++ci) {
    const DracoCase& dc = spec.cases[ci];
    const DracoController* ctrl_spec = &controller_of(dc);
    CaseResult& r = results[ci];
    DracoCurves& cv = curves[ci];
    cv.label = dc.name;
    cv.dashed = dc.payload_kg != spec.payloads_kg.front();
    for (std::size_t k = 0; k < spec.controllers.size(); ++k) {
      if (spec.controllers[k].name == dc.controller) cv.color = static_cast<int>(k);
    }
    nlohmann::json j;
    j["name"] = dc.name;
    j["controller"] = dc.controller;
    j["acceleration_law"] = ctrl_spec->acceleration;
    j["low_level_law"] = ctrl_spec->low_level;
    j["law"] = controller_json(*ctrl_spec);
    j["payload_kg"] = dc.payload_kg;
    j["payload_link"] = spec.payload_link;
    j["payload_known_to_controller"] = false;
    j["control_model"] = physics::to_string(spec.control_model);
    j["fell"] = r.fell;
    j["fall_time_s"] = r.fell ? nlohmann::json(r.fall_time_s) : nlohmann::json(nullptr);
    j["fall_reason"] = r.fall_reason;
    j["simulated_s"] = r.simulated_s;

    // Balance.
    const bool ok = !r.fell && r.max_torso_height_error_m <= spec.balance_height_m &&
                    r.max_foot_slip_m <= spec.balance_slip_m && r.max_foot_tilt_deg <= spec.balance_tilt_deg &&
                    r.qp_failures == 0;
    j["balance"] = {{"max_torso_height_error_m", r.max_torso_height_error_m},
                    {"max_com_error_m", r.max_com_error_m},
                    {"max_foot_slip_m", r.max_foot_slip_m},
                    {"max_foot_tilt_deg", r.max_foot_tilt_deg},
                    {"max_torso_tilt_deg", r.max_torso_tilt_deg},
                    {"max_abs_torque_Nm", r.max_abs_tau_Nm},
                    {"qp_failures", r.qp_failures},
                    {"damping_matrix_failures", r.damping_failures},
                    {"torso_height_target_m", r.torso_z0},
                    {"com_height_target_m", r.com_z_target},
                    {"criteria", {{"height_m", spec.balance_height_m},
                                  {"slip_m", spec.balance_slip_m},
                                  {"foot_tilt_deg", spec.balance_tilt_deg}}},
                    {"ok", ok}};
    j["qp"] = {{"failures", r.qp_failures},
               {"solve_time_wall_clock_us", {{"median", median(r.solve_time_us)},
                                             {"max", r.solve_time_us.empty() ? 0.0 : *std::max_element(
                                                                                       r.solve_time_us.begin(),
                                                                                       r.solve_time_us.end())}}},
               {"note", "solve times are wall-clock diagnostics: they differ from run to run"}};

    // Impulse (Fig. 7).
    j["overshoot_hip_pitch"] = nullptr;
    j["overshoot_knee"] = nullptr;
    if (spec.disturbance == "torso_pitch_impulse") {
      const std::int64_t i0 = std::llround(spec.impulse_time_s / spec.dt_s);
      nlohmann::json imp = nlohmann::json::object();
      for (const auto& [name, d] : {std::pair{aj.hip_name, aj.hip_dof}, std::pair{aj.knee_name, aj.knee_dof}}) {
        if (i0 >= r.steps) break;
        double slope = 0.0;
        const ImpulseMetrics m = impulse_of(spec, r, d, &slope, refs.empty() ? nullptr : &refs[ci]);
        imp[name] = {{"baseline_rad", r.q[d][i0]},
                     {"baseline", refs.empty() ? "q(t0) + drift fitted before the impulse" : "run without the impulse"},
                     {"baseline_drift_radps", slope},
                     {"peak_rad", m.peak},
                     {"peak_time_s", m.peak_time_s},
                     {"overshoot", m.overshoot},
                     {"settling_time_s", m.settling_time_s}};
      }
      j["impulse"] = imp;
      // Fig. 7 curves: from 0.2 s before the impulse to 2 s after, q - q_ref (or q - q(t0)).
      const CaseResult* ref = refs.empty() ? nullptr : &refs[ci];
      const std::int64_t b = std::max<std::int64_t>(0, i0 - std::llround(0.2 / spec.dt_s));
      const std::int64_t e = std::min<std::int64_t>(ref ? std::min(r.steps, ref->steps) : r.steps, i0 + std::llround(2.0 / spec.dt_s));
      for (std::int64_t i = b; i < e; ++i) {
        cv.t_s.push_back(static_cast<double>(i - i0) * spec.dt_s);
        cv.hip_rad.push_back(ref ? r.q[aj.hip_dof][i] - ref->q[aj.hip_dof][i] : r.q[aj.hip_dof][i] - r.q[aj.hip_dof][i0]);
        cv.knee_rad.push_back(ref ? r.q[aj.knee_dof][i] - ref->q[aj.knee_dof][i] : r.q[aj.knee_dof][i] - r.q[aj.knee_dof][i0]);
      }
      if (i0 < r.steps) {
        j["overshoot_hip_pitch"] = imp[aj.hip_name]["overshoot"];
        j["overshoot_knee"] = imp[aj.knee_name]["overshoot"];
      }
    }

    // Loops of the low level (Fig. 8): one window per push period after the skipped cycles.
    nlohmann::json loops = nlohmann::json::object();
    if (spec.disturbance == "sine_push") {
      const std::int64_t per = std::llround(1.0 / (spec.push_frequency_hz * spec.dt_s));
      const std::int64_t first = std::llround(spec.push_start_s / spec.dt_s) + spec.push_skip_cycles * per;
      std::vector<double> lt, ldof;
      std::vector<std::vector<double>> ldq(aj.loop_dofs.size()), ltau(aj.loop_dofs.size());
      for (size_t a = 0; a < aj.loop_dofs.size(); ++a) {
        const int d = aj.loop_dofs[a];
        const int slot = leg_slot_of_dof(*nominal)[d];
        const double k = ctrl_spec->ll_k_Nm_per_rad[slot];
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
        // The last full cycle of each joint, for the Fig. 8 plot.
        const std::int64_t last_b = r.steps >= first + per ? first + ((r.steps - first) / per - 1) * per : -1;
        if (last_b >= 0) {
          for (std::int64_t i = last_b; i < last_b + per; ++i) {
            if (a == 0) lt.push_back(static_cast<double>(i) * spec.dt_s);
            ldq[a].push_back(r.dq[d][i]);
            ltau[a].push_back(r.tau_ll[d][i]);
          }
        }
      }
      cv.loop_dq_rad = ldq;
      cv.loop_tau_Nm = ltau;
      if (ctx.out && !lt.empty()) {
        CsvTable csv;
        csv.add("t_s", lt);
        for (size_t a = 0; a < aj.loop_dofs.size(); ++a) {
          csv.add(aj.loop_names[a] + "_dq_rad", ldq[a]);
          csv.add(aj.loop_names[a] + "_tau_ll_Nm", ltau[a]);
        }
        ctx.out->write_csv(dc.name + "/loops.csv", csv);
      }
    }
    j["loops"] = loops;
    nlohmann::json energy = nlohmann::json::object();
    for (auto it = loops.begin(); it != loops.end(); ++it) energy[it.key()] = it.value()["energy_per_cycle_J"];
    j["loop_energy_J"] = energy;
    cases.push_back(j);

  }
  ctx.summary["cases"] = cases;
  ctx.summary["disturbance"] = spec.disturbance;

  // Fig. 7 comparison: overshoot of each controller relative to the first one, per payload.
  if (spec.disturbance == "torso_pitch_impulse" && spec.controllers.size() >= 2) {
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
    ctx.summary["overshoot_by_payload"] = cmp;
  }

  write_draco_figures(ctx, media, aj.hip_name, aj.knee_name, aj.loop_names, curves);
  if (record_poses) {
    std::vector<std::string> labels;
    std::vector<const DracoPoseTrace*> traces;
    for (int ci = 0; ci < nc; ++ci) {
      labels.push_back(spec.cases[ci].name);
      traces.push_back(&results[ci].poses);
    }
    write_draco_media(ctx, media, spec.duration_s, drawn_model, labels, traces);
  }
}

}  // namespace phd::exp
