// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/rod_spec.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "experiments/experiment.h"
#include "experiments/resources.h"
#include "experiments/rod_keys.h"
#include "physics/errors.h"
#include "physics/single_dof.h"

namespace phd::exp {
namespace {

struct ControllerSpec {
  ctrl::JointImpedance law;
  bool match = false;           // PD: b = "match"
  std::string match_to;         // PD: controller whose FRF PD is synced to
  bool matched_stiffness = false;  // PHD: k = k_PD / (1 - beta), eq. 26
  std::string matched_to;       // PHD: the PD controller giving k_PD
};

ctrl::ImpedanceType law_type(const std::string& word) {
  if (word == "pd") return ctrl::ImpedanceType::Pd;
  if (word == "phd") return ctrl::ImpedanceType::Phd;
  if (word == "hyperbola") return ctrl::ImpedanceType::Hyperbola;
  return ctrl::ImpedanceType::Reid;
}

double read_beta(Config& c, const std::string& p) {
  const KeyTable& t = rod_keys();
  if (c.has(p + ".epsilon")) {
    if (c.has(p + ".beta")) c.fail(p + ".beta", "either beta or epsilon, not both");
    const double beta = ctrl::beta_from_epsilon(c.number(t, p + ".epsilon"));
    if (!(beta < 1.0)) c.fail(p + ".epsilon", "a number in (0, 1] (epsilon <= 0 gives beta >= 1: no proactive stiffness)");
    return beta;
  }
  return c.number(t, p + ".beta");
}

ControllerSpec read_controller(Config& c, const std::string& name) {
  const KeyTable& t = rod_keys();
  const std::string p = "controller." + name;
  if (!c.has(p)) c.fail(p, "a [" + p + "] table for the controller listed in cases.controllers");
  const std::vector<std::string>& laws = t.at(p + ".type").choices;
  const bool known = std::find(laws.begin(), laws.end(), name) != laws.end();
  const std::string type = c.text(t, p + ".type", {.def = known ? KeyDefault(name) : KeyDefault()});
  ControllerSpec s;
  s.law.type = law_type(type);
  switch (s.law.type) {
    case ctrl::ImpedanceType::Pd: {
      s.law.pd.k_Nm_per_rad = c.number(t, p + ".k");
      const auto b = c.number_or_word(t, p + ".b");
      s.match_to = c.text(t, p + ".match_to");  // used when b = "match"
      s.match = std::holds_alternative<std::string>(b);
      if (!s.match) s.law.pd.b_Nms_per_rad = std::get<double>(b);
      break;
    }
    case ctrl::ImpedanceType::Phd:
      s.matched_stiffness = c.text(t, p + ".stiffness") == "matched";
      s.law.phd.beta = read_beta(c, p);
      if (s.matched_stiffness) {
        s.matched_to = c.text(t, p + ".matched_to");
      } else {
        s.law.phd.k_Nm_per_rad = c.number(t, p + ".k");
      }
      s.law.phd.n_Nm = c.number(t, p + ".n");
      s.law.phd.d_rad_s = c.number(t, p + ".d");
      break;
    case ctrl::ImpedanceType::Hyperbola:
      s.law.hyperbola.k_Nm_per_rad = c.number(t, p + ".k");
      s.law.hyperbola.beta = read_beta(c, p);
      s.law.hyperbola.lambda_Nm2 = c.number(t, p + ".lambda");
      break;
    case ctrl::ImpedanceType::Reid:
      s.law.reid.k_Nm_per_rad = c.number(t, p + ".k");
      s.law.reid.eta = c.number(t, p + ".eta");
      break;
  }
  return s;
}

physics::UrdfLoadOptions urdf_options(const RodSpec& s, bool load_meshes) {
  physics::UrdfLoadOptions opt;
  opt.load_meshes = load_meshes;
  opt.fixed_base = true;  // the rig is bolted down: its base links are never simulated
  opt.repair_inertia = s.repair_inertia;
  opt.repair_key = "robot.repair_inertia";
  opt.package_path = s.package_path;
  opt.data_roots = s.data_roots;
  return opt;
}

std::string moving_joint_names(const physics::RobotModel& m) {
  std::string names;
  for (const physics::Joint& j : m.joints) {
    if (j.moves()) names += (names.empty() ? "" : ", ") + j.name;
  }
  return names.empty() ? std::string("none") : names;
}

std::string limits_text(const physics::Joint& j) {
  char buf[120];
  std::snprintf(buf, sizeof buf, "[%g, %g] %s", j.lower, j.upper, j.type == physics::JointType::Prismatic ? "m" : "rad");
  return buf;
}

std::string short_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// robot.joint picks the moving joint (default: the model's only one).
int select_joint(Config& c, const RodSpec& s, const physics::RobotModel& m) {
  const KeyTable& t = rod_keys();
  if (!c.has("robot.joint")) {  // not read otherwise: the resolved file of a one-joint rig stays as it was
    if (m.num_dofs == 1) return m.dof_joints[0];
    c.fail("robot.joint", "the name of the joint to move (" + s.urdf_path + " has " + std::to_string(m.num_dofs) +
                              " moving joints: " + moving_joint_names(m) + ")");
  }
  const std::string name = c.text(t, "robot.joint");
  const int j = m.joint_index(name);
  if (j < 0 || !m.joints[j].moves()) {
    c.fail("robot.joint", "a moving joint of " + s.urdf_path + " (" + (j < 0 ? "no joint '" : "joint '") + name +
                              (j < 0 ? "'" : "' is fixed") + "; its moving joints: " + moving_joint_names(m) + ")");
  }
  const physics::Joint& joint = m.joints[j];
  if (!joint.mimic_joint.empty()) {
    c.fail("robot.joint", "a joint that is not a <mimic> (joint '" + name + "' follows '" + joint.mimic_joint +
                              "': select that one)");
  }
  if (joint.type != physics::JointType::Revolute && joint.type != physics::JointType::Continuous) {
    c.fail("robot.joint", "a revolute or continuous joint (joint '" + name + "' is prismatic)");
  }
  return j;
}

// Joint j is a <mimic> of the moving joint.
bool follows(const physics::RobotModel& m, size_t j, int moving) {
  return m.joints[j].moves() && !m.joints[j].mimic_joint.empty() && m.joint_index(m.joints[j].mimic_joint) == moving;
}

// Every other moving joint is locked: at robot.locked_positions_rad.<name>, default 0 clamped into its
// limits; a <mimic> joint at multiplier * (its master's position) + offset, as the URDF says, and one whose
// master is the moving joint follows it (it is not locked).
std::vector<double> locked_positions(Config& c, RodSpec& s, const physics::RobotModel& m, int moving) {
  const KeyTable& t = rod_keys();
  const std::string table = "robot.locked_positions_rad";
  for (const std::string& name : c.table_keys(table)) {
    const int j = m.joint_index(name);
    const std::string key = table + "." + name;
    if (j < 0 || !m.joints[j].moves()) {
      c.fail(key, "a moving joint's name (" + s.urdf_path + " moves " + moving_joint_names(m) + ")");
    }
    if (j == moving) c.fail(key, "no entry for robot.joint '" + name + "' (it moves; its start is reference.q_des_rad)");
    if (!m.joints[j].mimic_joint.empty()) {
      const bool follows_moving = m.joint_index(m.joints[j].mimic_joint) == moving;
      c.fail(key, "no entry: joint '" + name + "' follows joint '" + m.joints[j].mimic_joint + "' by its <mimic> (" +
                      (follows_moving ? std::string("robot.joint: it moves with it") : std::string("lock that one")) + ")");
    }
  }
  std::vector<double> q(m.joints.size(), 0.0);
  for (int pass = 0; pass < 2; ++pass) {  // masters first, then the joints that mimic them
    for (size_t j = 0; j < m.joints.size(); ++j) {
      const physics::Joint& joint = m.joints[j];
      if (!joint.moves() || static_cast<int>(j) == moving || joint.mimic_joint.empty() != (pass == 0)) continue;
      if (pass == 1) {
        const int master = m.joint_index(joint.mimic_joint);
        if (master != moving) q[j] = joint.mimic_multiplier * q[master] + joint.mimic_offset;
        continue;  // a follower of the moving joint is set by the simulation
      }
      const std::string key = table + "." + joint.name;
      if (c.has(key)) {
        q[j] = c.number(t, key);
        if (joint.has_position_limits && (q[j] < joint.lower || q[j] > joint.upper)) {
          c.fail(key, "a position inside joint '" + joint.name + "''s limits " + limits_text(joint));
        }
      } else if (joint.has_position_limits) {
        q[j] = std::clamp(0.0, joint.lower, joint.upper);
      }
    }
  }
  for (size_t j = 0; j < m.joints.size(); ++j) {
    if (m.joints[j].moves() && static_cast<int>(j) != moving && !follows(m, j, moving)) {
      s.locked_positions_rad[m.joints[j].name] = q[j];
    }
  }
  return q;
}

// A <mimic> follower of the moving joint: the set point and the stepped one put it inside its own limits,
// and the RK4 closed form (one rigid body) cannot integrate it.
void check_followers(Config& c, const RodSpec& s, const physics::RobotModel& m, int moving) {
  for (size_t j = 0; j < m.joints.size(); ++j) {
    if (!follows(m, j, moving)) continue;
    const physics::Joint& f = m.joints[j];
    if (s.engine == RodEngine::kRk4) {
      c.fail("sim.engine", "\"bullet\": joint '" + f.name + "' follows robot.joint '" + s.joint +
                               "' by its <mimic>, and \"rk4\" integrates one rigid body on one joint");
    }
    if (!f.has_position_limits) continue;
    auto outside = [&](double q) {
      const double qf = f.mimic_multiplier * q + f.mimic_offset;
      return qf < f.lower || qf > f.upper;
    };
    const std::string why = " (joint '" + f.name + "' follows it by its <mimic>: multiplier " +
                            short_number(f.mimic_multiplier) + ", offset " + short_number(f.mimic_offset) +
                            ", limits " + limits_text(f) + ")";
    if (outside(s.q_des_rad)) c.fail("reference.q_des_rad", "a set point that keeps the <mimic> follower inside its limits" + why);
    if (s.reference == RodReference::kStep && outside(s.q_des_rad + s.step_rad)) {
      c.fail("reference.step_rad", "a step that keeps the <mimic> follower inside its limits" + why);
    }
  }
}

// The set point is the start position too: it, and the stepped set point, must be inside the joint's limits
// (outside them Bullet's limit constraint throws the link).
void check_reference_limits(Config& c, const RodSpec& s, const physics::Joint& joint) {
  if (!joint.has_position_limits) return;
  auto outside = [&](double q) { return q < joint.lower || q > joint.upper; };
  if (outside(s.q_des_rad)) {
    c.fail("reference.q_des_rad", "a set point (also the start position) inside joint '" + joint.name + "''s limits " +
                                      limits_text(joint));
  }
  if (s.reference == RodReference::kStep && outside(s.q_des_rad + s.step_rad)) {
    c.fail("reference.step_rad", "a step keeping the set point inside joint '" + joint.name + "''s limits " +
                                     limits_text(joint) + " (q_des + step = " + short_number(s.q_des_rad + s.step_rad) + ")");
  }
}

// The tip link must exist and load the joint: it is carried by the moving joint, not on the fixed base.
void check_tip_link(Config& c, const RodSpec& s, const physics::RobotModel& probe) {
  physics::single_dof_dynamics(probe, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.0, 0.0, -s.gravity_mps2));
  const int tip = probe.link_index(s.tip_link);
  if (tip < 0) {
    std::string names;
    for (const auto& l : probe.links) names += (names.empty() ? "" : ", ") + l.name;
    c.fail("robot.tip_link", "a link of " + s.urdf_path + " (it has " + names + ")");
  }
  auto moved_by_joint = [&](int link) {
    for (int l = link; probe.links[l].parent_joint >= 0; l = probe.joints[probe.links[l].parent_joint].parent_link) {
      if (probe.joints[probe.links[l].parent_joint].moves()) return true;
    }
    return false;
  };
  if (!moved_by_joint(tip)) {
    std::string names;
    for (size_t l = 0; l < probe.links.size(); ++l) {
      if (moved_by_joint(static_cast<int>(l))) names += (names.empty() ? "" : ", ") + probe.links[l].name;
    }
    c.fail("robot.tip_link", "a link moved by the joint '" + s.joint + "' of " + s.urdf_path + " (" + names +
                                 "), not one fixed to the base");
  }
}

void read_sim_and_robot(Config& c, RodSpec& s) {
  const KeyTable& t = rod_keys();
  s.dt_s = c.number(t, "sim.dt_s");
  s.duration_s = c.number(t, "sim.duration_s");
  s.gravity_mps2 = c.number(t, "sim.gravity_mps2");
  s.engine = c.text(t, "sim.engine") == "rk4" ? RodEngine::kRk4 : RodEngine::kBullet;
  s.urdf_path = resolve_data_path(c, "robot.urdf", c.text(t, "robot.urdf"));
  s.tip_link = c.text(t, "robot.tip_link");
  // Read only when given, so the resolved file of a shipped rig is unchanged.
  if (c.has("robot.repair_inertia")) s.repair_inertia = c.flag(t, "robot.repair_inertia");
  s.package_path = read_package_path(c, t);
  s.data_roots = mesh_data_roots(c);
}

// The model read once to choose and lock the joints and to check the tip link and the set point.
// Its meshes are parsed once (and dropped), as a drawn scene reads them: a file that is no mesh is refused now.
void read_joints(Config& c, RodSpec& s) {
  physics::UrdfLoadOptions opt = urdf_options(s, false);
  opt.validate_meshes = true;
  const physics::RobotModel full = physics::load_urdf(s.urdf_path, opt);
  const int moving = select_joint(c, s, full);
  s.joint = full.joints[moving].name;
  const std::vector<double> locked = locked_positions(c, s, full, moving);
  check_reference_limits(c, s, full.joints[moving]);
  check_followers(c, s, full, moving);
  check_tip_link(c, s, physics::lock_all_joints_but(full, moving, locked));
}

// Keys of the variants not chosen are still read (and checked), so that switching a type with --set
// keeps the file valid; they simply have no effect.
void read_reference_and_excitation(Config& c, RodSpec& s) {
  const KeyTable& t = rod_keys();
  const std::string reference = c.text(t, "reference.type");
  s.reference = reference == "step" ? RodReference::kStep : RodReference::kConstant;
  s.q_des_rad = c.number(t, "reference.q_des_rad");
  s.step_rad = c.number(t, "reference.step_rad");
  s.step_time_s = c.number(t, "reference.step_time_s", {.max = s.duration_s});

  const std::string excitation = c.text(t, "excitation.type");
  s.excitation = excitation == "chirp" ? RodExcitation::kChirp
                 : excitation == "impulse" ? RodExcitation::kImpulse
                                           : RodExcitation::kNone;
  const double nyquist_hz = 0.5 / s.dt_s;
  s.chirp.f0_hz = c.number(t, "excitation.f0_hz", {.max = nyquist_hz});
  s.chirp.f1_hz = c.number(t, "excitation.f1_hz", {.max = nyquist_hz});
  if (!(s.chirp.f1_hz > s.chirp.f0_hz)) c.fail("excitation.f1_hz", "a frequency above excitation.f0_hz");
  s.chirp.amplitude = c.number(t, "excitation.amplitude_Nm");
  s.chirp.start_s = c.number(t, "excitation.start_s", {.max = s.duration_s});
  const double left_s = s.duration_s - s.chirp.start_s;
  s.chirp.duration_s = c.number(t, "excitation.duration_s", {.max = left_s, .def = left_s});

  s.pulse.impulse = c.number(t, "excitation.impulse_Nms");
  if (s.excitation == RodExcitation::kImpulse && s.pulse.impulse == 0.0) {
    c.fail("excitation.impulse_Nms", "a non-zero impulse (N m s): the response metrics measure what it causes");
  }
  s.pulse.start_s = c.number(t, "excitation.time_s", {.max = s.duration_s});
  s.pulse.width_s = c.number(t, "excitation.width_s", {.min = s.dt_s, .max = s.duration_s});
}

void read_plant(Config& c, RodSpec& s) {
  const KeyTable& t = rod_keys();
  s.gravity_compensation = c.flag(t, "gravity_compensation.enabled");
  s.gcomp_mass_error = c.number(t, "gravity_compensation.mass_error");
  s.q_sensor.noise_std = c.number(t, "sensor.q_noise_rad");
  s.q_sensor.quantum = c.number(t, "sensor.q_quantum_rad");
  s.qd_sensor.noise_std = c.number(t, "sensor.qd_noise_rad_s");
  s.filter_velocity = c.flag(t, "filter.velocity");
  s.filter_torque = c.flag(t, "filter.torque");
  s.filter.cutoff_rad_s = c.number(t, "filter.cutoff_rad_s", {.max = M_PI / s.dt_s * 0.999});
  s.filter.damping = c.number(t, "filter.damping");
  s.torque_limit_Nm = c.number(t, "actuator.torque_limit_Nm");
}

void read_analysis_and_output(Config& c, RodSpec& s) {
  const KeyTable& t = rod_keys();
  const std::vector<double> band = c.numbers(t, "analysis.fit_band_hz", {.max = 0.5 / s.dt_s});
  if (!(band[1] > band[0])) c.fail("analysis.fit_band_hz", "[f_lo, f_hi] with 0 < f_lo < f_hi (Hz)");
  s.fit_f_lo_hz = band[0];
  s.fit_f_hi_hz = band[1];
  // The FRF resolution is 1 / duration: the eq. 13 fit needs a handful of bins inside its band.
  const double bins = (std::min(band[1], s.chirp.f1_hz) - std::max(band[0], s.chirp.f0_hz)) * s.duration_s;
  if (s.excitation == RodExcitation::kChirp && bins < 8.0) {
    char why[200];
    std::snprintf(why, sizeof why,
                  "at least 8 FRF bins in the band (a %g s record resolves %g Hz: %.1f bins; widen the band or "
                  "lengthen sim.duration_s)",
                  s.duration_s, 1.0 / s.duration_s, bins);
    c.fail("analysis.fit_band_hz", why);
  }
  s.loop_band = c.number(t, "analysis.loop_band");
  // The loops are the chirp's cycles: a frequency outside the sweep has none near it.
  s.loop_frequencies_hz = s.excitation == RodExcitation::kChirp
      ? c.numbers(t, "analysis.loop_frequencies_hz", {.min = s.chirp.f0_hz, .max = s.chirp.f1_hz})
      : c.numbers(t, "analysis.loop_frequencies_hz", {.max = 0.5 / s.dt_s});
  s.write_timeseries = c.flag(t, "output.timeseries");
  s.timeseries_format = timeseries_format_from_name(c.text(t, "output.timeseries_format"));
  s.decimate = static_cast<int>(c.integer(t, "output.decimate"));
}

// Every controller table is read and checked; the cases use the listed ones. Eq. 26 stiffness and the
// "match" targets are resolved against the other tables.
std::map<std::string, ControllerSpec> read_controllers(Config& c, const RodSpec& s, const std::vector<std::string>& names) {
  std::map<std::string, ControllerSpec> specs;
  for (const std::string& n : c.table_keys("controller")) {
    c.check_name("controller." + n, n);  // it names the case folders
    specs[n] = read_controller(c, n);
  }
  for (const std::string& n : names) {
    if (!specs.count(n)) specs[n] = read_controller(c, n);  // fails: no such table
  }
  for (auto& [n, sp] : specs) {
    if (std::find(names.begin(), names.end(), n) == names.end()) continue;
    if (sp.matched_stiffness) {
      auto it = specs.find(sp.matched_to);
      if (it == specs.end() || it->second.law.type != ctrl::ImpedanceType::Pd) {
        c.fail("controller." + n + ".matched_to", "the name of a PD controller of this file");
      }
      sp.law.phd.k_Nm_per_rad = ctrl::matched_phd_stiffness(it->second.law.pd.k_Nm_per_rad, sp.law.phd.beta);
    }
    if (sp.match) {
      if (s.excitation != RodExcitation::kChirp) c.fail("controller." + n + ".b", "a number: \"match\" needs excitation.type = \"chirp\"");
      auto it = specs.find(sp.match_to);
      const bool listed = std::find(names.begin(), names.end(), sp.match_to) != names.end();
      if (it == specs.end() || it->second.match || !listed) {
        c.fail("controller." + n + ".match_to", "a controller listed in cases.controllers with a fixed law");
      }
    }
  }
  return specs;
}

void read_cases(Config& c, RodSpec& s, const std::vector<double>& masses) {
  const KeyTable& t = rod_keys();
  const std::vector<std::string> names = c.texts(t, "cases.controllers", {.def = c.table_keys("controller")});
  std::map<std::string, ControllerSpec> specs = read_controllers(c, s, names);
  check_case_count(c, "robot.tip_masses_kg", names.size(), "cases.controllers", masses.size(), "robot.tip_masses_kg");
  for (const std::string& n : names) {
    for (double m : masses) {
      RodCase rc;
      rc.controller = n;
      rc.name = n + "_m" + exact_label(m) + "kg";
      rc.law = specs[n].law;
      rc.tip_mass_kg = m;
      rc.match_pd_damping = specs[n].match;
      rc.match_to = specs[n].match_to;
      s.cases.push_back(rc);
    }
  }
}

}  // namespace

const char* to_string(RodExcitation e) {
  switch (e) {
    case RodExcitation::kChirp: return "chirp";
    case RodExcitation::kImpulse: return "impulse";
    case RodExcitation::kNone: return "none";
  }
  return "";
}

RodSpec read_rod_spec(Config& c) {
  RodSpec s;
  read_sim_and_robot(c, s);
  // Distinct: each mass names a case folder.
  const std::vector<double> masses = c.numbers(rod_keys(), "robot.tip_masses_kg");
  read_reference_and_excitation(c, s);
  read_joints(c, s);
  read_plant(c, s);
  read_analysis_and_output(c, s);
  read_cases(c, s, masses);
  return s;
}

std::shared_ptr<const physics::RobotModel> load_rod_model(const RodSpec& spec, double tip_mass_kg, bool load_meshes) {
  physics::UrdfLoadOptions opt = urdf_options(spec, load_meshes);
  opt.link_mass_kg[spec.tip_link] = tip_mass_kg;
  const physics::RobotModel full = physics::load_urdf(spec.urdf_path, opt);
  // No joint named (a spec built by hand): the model's only moving joint.
  const int moving = spec.joint.empty() && full.num_dofs == 1 ? full.dof_joints[0] : full.joint_index(spec.joint);
  if (moving < 0 || !full.joints[moving].moves()) {
    throw InputError(spec.urdf_path + ": no moving joint '" + spec.joint + "'; its moving joints: " + moving_joint_names(full));
  }
  std::vector<double> locked(full.joints.size(), 0.0);
  for (size_t j = 0; j < full.joints.size(); ++j) {
    if (auto it = spec.locked_positions_rad.find(full.joints[j].name); it != spec.locked_positions_rad.end()) locked[j] = it->second;
  }
  return std::make_shared<const physics::RobotModel>(physics::lock_all_joints_but(full, moving, locked));
}

std::int64_t rod_steps(const RodSpec& spec) { return std::llround(spec.duration_s / spec.dt_s); }

double rod_sample_time(const RodSpec& spec, std::int64_t i) {
  const double rate_hz = std::round(1.0 / spec.dt_s);
  const bool whole_rate = std::abs(rate_hz * spec.dt_s - 1.0) < 1e-12;
  return whole_rate ? static_cast<double>(i) / rate_hz : static_cast<double>(i) * spec.dt_s;
}

}  // namespace phd::exp
