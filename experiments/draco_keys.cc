// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/draco_keys.h"

#include <limits>
#include <string>
#include <vector>

#include "experiments/draco_media.h"
#include "experiments/media_keys.h"
#include "physics/draco_robot.h"

namespace phd::exp {
namespace {

using V = std::vector<double>;
constexpr const char* kLeg = " (1 value for every leg joint, or 5: hip_yaw, hip_roll, hip_pitch, knee, ankle)";
constexpr const char* kRole = " (1 value for every leg joint, or 5 by role: hip_yaw, hip_roll, hip_pitch, knee, ankle)";

KeySpec number(std::string key, double def, double lo, double hi, std::string unit, std::string what,
               std::string note = "") {
  return {.key = std::move(key), .type = KeyType::kNumber, .def = def, .min = lo, .max = hi, .unit = std::move(unit),
          .description = std::move(what), .range_note = std::move(note)};
}

KeySpec integer(std::string key, std::int64_t def, double lo, double hi, std::string what) {
  return {.key = std::move(key), .type = KeyType::kInteger, .def = def, .min = lo, .max = hi,
          .description = std::move(what)};
}

KeySpec flag(std::string key, bool def, std::string what) {
  return {.key = std::move(key), .type = KeyType::kBool, .def = def, .description = std::move(what)};
}

KeySpec choice(std::string key, std::string def, std::vector<std::string> words, std::string what) {
  return {.key = std::move(key), .type = KeyType::kChoice, .def = std::move(def), .choices = std::move(words),
          .description = std::move(what)};
}

KeySpec text(std::string key, std::string def, std::string what) {
  return {.key = std::move(key), .type = KeyType::kString, .def = std::move(def), .description = std::move(what)};
}

// Per leg joint gains: 1 or 5 numbers, the same for both legs.
KeySpec leg(const std::string& name, V def, double lo, double hi, std::string unit, const std::string& what,
            std::string note = "") {
  return {.key = "controller.<name>." + name, .type = KeyType::kNumbers, .def = std::move(def), .min = lo, .max = hi,
          .unit = std::move(unit), .description = what + kLeg, .range_note = std::move(note), .min_items = 1,
          .max_items = 5};
}

std::vector<KeySpec> top_and_sim() {
  const physics::draco::LayoutSpec layout;
  return {
      {.key = "name", .type = KeyType::kName, .description = "experiment name (names the run folder)",
       .default_note = "the file's name without .toml"},
      text("description", "", "one line saying what the experiment shows"),
      {.key = "kind", .type = KeyType::kChoice, .choices = {"draco"}, .description = "experiment kind"},
      integer("seed", 1, -9.2e18, 9.2e18, "random seed (the DRACO runs draw no random numbers)"),
      number("sim.dt_s", 1e-3, 1e-4, 5e-3, "s", "control and simulation time step"),
      number("sim.duration_s", 30.0, 1e-2, 3600.0, "s", "simulated time of every case"),
      number("sim.gravity_mps2", 9.81, 0.0, 100.0, "m/s^2", "gravity (downwards)"),
      number("sim.ground_friction", 0.7, 0.0, 10.0, "", "Coulomb coefficient of the ground plane"),
      integer("sim.solver_iterations", 10, 1, 1000, "Bullet constraint solver iterations per step"),
      {.key = "robot.urdf", .type = KeyType::kString, .def = std::string(physics::draco::kUrdfPath),
       .description = "the robot's URDF (relative: where --set gave it, beside the file, then in the data folder)",
       .range_note = "an existing URDF file"},
      text("robot.payload_link", "torso", "link carrying the payload (simulated robot only; default: robot.torso_link)"),
      number("robot.knee_rad", physics::draco::kNominalKnee_rad, physics::draco::kKneeRange_rad[0],
             physics::draco::kKneeRange_rad[1], "rad", "knee angle of the nominal stance"),
      {.key = "robot.torso_height_m", .type = KeyType::kNumber, .min = 1e-3, .max = 100.0, .unit = "m",
       .description = "nominal stance by torso height instead: the knee bend putting the torso link origin this high "
                      "(replaces robot.knee_rad)",
       .default_note = "none: the stance of robot.knee_rad",
       .range_note = "within the stance's reach (robot.knee_rad's range)"},
      {.key = "robot.armature_kgm2", .type = KeyType::kNumbers, .def = V(layout.armature_kgm2.begin(), layout.armature_kgm2.end()),
       .min = 0.0, .max = 100.0, .unit = "kg m^2",
       .description = "reflected rotor inertia (rotor inertia x gear ratio^2) per leg joint, simulated and modelled" +
                      std::string(kRole),
       .min_items = 1, .max_items = 5},
      flag("robot.repair_inertia", false,
           "replace an unphysical <inertia> of a moving link by the nearest physical tensor (a warning per link)"),
      {.key = "robot.package_path", .type = KeyType::kStrings, .def = std::vector<std::string>{},
       .description = "folders searched for package://<name>/ before $PHDLAB_PACKAGE_PATH, $ROS_PACKAGE_PATH and the URDF's folders",
       .range_note = "folders (relative: to the experiment file, or to where --set gave them)", .min_items = 0},
      text("robot.torso_link", layout.torso, "the torso: the URDF's root link, the floating base (z up, x forward)"),
      {.key = "robot.payloads_kg", .type = KeyType::kNumbers, .def = V{0.0}, .min = 0.0, .max = 200.0, .unit = "kg",
       .description = "extra mass on robot.payload_link of the simulated robot, one case per value (controller not told)",
       .min_items = 1, .distinct = true},
      choice("robot.control_model", "mujoco", {"mujoco", "dart"}, "the whole-body controller's rigid-body model"),
  };
}

// [robot.joints], [robot.left_foot], [robot.right_foot]: the biped's layout (physics/draco_robot.h).
std::vector<KeySpec> layout_keys() {
  const physics::draco::LayoutSpec layout;
  std::vector<KeySpec> keys;
  for (int side : {physics::draco::kLeft, physics::draco::kRight}) {
    const std::string s = physics::draco::side_name(side);
    for (int role = 0; role < physics::draco::kLegJoints; ++role) {
      const std::string& r = physics::draco::joint_roles()[role];
      keys.push_back(text("robot.joints." + s + "_" + r, layout.joints[side][role],
                          "the URDF's revolute joint of the " + s + " " + r + " (legs: torso -> hip_yaw -> hip_roll -> "
                          "hip_pitch -> knee -> ankle -> foot)"));
    }
  }
  for (int side : {physics::draco::kLeft, physics::draco::kRight}) {
    const std::string p = std::string("robot.") + physics::draco::side_name(side) + "_foot.";
    const std::string from = "from the foot link's collision geometry (bounding box: sole on its thinnest axis)";
    keys.push_back(text(p + "link", layout.feet[side].link, std::string("the ") + physics::draco::side_name(side) +
                                                                 " foot link (carried by the ankle joint)"));
    keys.push_back({.key = p + "toe_m", .type = KeyType::kNumberTriple, .min = -10.0, .max = 10.0, .unit = "m",
                    .description = "line foot: toe contact point in the foot link frame", .default_note = from});
    keys.push_back({.key = p + "heel_m", .type = KeyType::kNumberTriple, .min = -10.0, .max = 10.0, .unit = "m",
                    .description = "line foot: heel contact point in the foot link frame", .default_note = from});
    keys.push_back({.key = p + "sole_normal", .type = KeyType::kNumberTriple, .min = -1.0, .max = 1.0,
                    .description = "the sole's normal pointing up into the foot, in the foot link frame (non-zero)",
                    .default_note = from});
  }
  return keys;
}

std::vector<KeySpec> wbc() {
  const std::string w = "QP weight of eq. 15: ";
  return {
      number("wbc.qdd_weight", 100.0, 1e-6, 1e6, "", w + "joint accelerations' deviation from qdd_WBC"),
      number("wbc.tangential_force_weight", 1.0, 1e-6, 1e6, "", w + "tangential contact forces"),
      number("wbc.normal_force_weight", 0.01, 1e-6, 1e6, "", w + "normal contact forces"),
      number("wbc.contact_acceleration_weight", 1000.0, 1e-6, 1e6, "", w + "contact point accelerations"),
      number("wbc.friction_coefficient", 0.5, 1e-3, 10.0, "", "friction cone of the QP's contact forces"),
      number("wbc.normal_force_max_N", 500.0, 1.0, 1e5, "N", "largest normal force per contact point"),
      number("wbc.torque_min_Nm", -100.0, -1e4, 1e4, "N m", "lowest joint torque of the QP"),
      number("wbc.torque_max_Nm", 100.0, -1e4, 1e4, "N m", "highest joint torque of the QP", "> wbc.torque_min_Nm"),
      flag("wbc.eliminate_contact_accelerations", true, "solve the reduced QP (same optimum, faster)"),
      number("wbc.singular_value_threshold", 1e-4, 0.0, 1.0, "", "KinWBC pseudo-inverse cut-off"),
      choice("wbc.q_des_integration", "from_current", {"from_current", "from_previous"},
             "q_des integrated from the measured q or from the previous q_des"),
      flag("wbc.contact_consistent_base_feedback", true, "base rows of qdd_WBC follow the joint feedback"),
      number("wbc.output_torque_limit_Nm", 150.0, 1e-3, 1e4, "N m", "clamp of the torque sent to the joints"),
      number("wbc.com_kp_per_s2", 0.0, 0.0, 1e6, "1/s^2", "COM task stiffness (task-space acceleration feedback)"),
      number("wbc.com_kd_per_s", 0.0, 0.0, 1e4, "1/s", "COM task damping"),
      number("wbc.torso_kp_per_s2", 0.0, 0.0, 1e6, "1/s^2", "torso orientation task stiffness"),
      number("wbc.torso_kd_per_s", 0.0, 0.0, 1e4, "1/s", "torso orientation task damping"),
  };
}

std::vector<KeySpec> disturbance_and_checks() {
  const double inf = std::numeric_limits<double>::infinity();
  return {
      choice("disturbance.type", "none", {"none", "sine_push", "torso_pitch_impulse"},
             "none; F_z = A sin(2 pi f (t - start)) through the COM (Figs. 8-9); torso pitch command pulse (Fig. 7)"),
      number("disturbance.amplitude_N", 40.0, 1e-3, 1e4, "N", "sine_push: amplitude A"),
      number("disturbance.frequency_hz", 1.0, 0.01, inf, "Hz", "sine_push: frequency f", "<= 0.1 / sim.dt_s"),
      number("disturbance.start_s", 1.0, 0.0, inf, "s", "sine_push: start time", "<= sim.duration_s"),
      integer("disturbance.skip_cycles", 2, 0, 1e6, "sine_push: push periods left out of the loop energies (transient)"),
      number("disturbance.impulse_rad_s", 0.005, -1.0, 1.0, "rad s", "torso_pitch_impulse: area of the pitch pulse",
             "non-zero"),
      number("disturbance.time_s", 1.0, 0.0, inf, "s", "torso_pitch_impulse: pulse start", "<= sim.duration_s"),
      number("disturbance.width_s", 0.05, 0.0, inf, "s", "torso_pitch_impulse: pulse width",
             ">= sim.dt_s, <= sim.duration_s"),
      number("disturbance.detrend_s", 0.5, 0.0, 3600.0, "s",
             "torso_pitch_impulse: drift fitted over this window before the pulse (without reference_run)"),
      flag("disturbance.reference_run", true, "torso_pitch_impulse: response = run - the same run without the pulse"),
      number("fall.height_drop_m", 0.15, 1e-3, 1.0, "m", "fall: torso origin below its initial height by this"),
      number("fall.torso_tilt_deg", 30.0, 0.1, 90.0, "deg", "fall: torso tilt from the vertical"),
      number("fall.foot_tilt_deg", 15.0, 0.1, 90.0, "deg", "fall: a foot tilted beyond this ..."),
      number("fall.foot_lift_m", 0.03, 1e-3, 1.0, "m", "... or its lowest contact point this high ..."),
      number("fall.foot_time_s", 0.2, 0.0, 10.0, "s", "... for longer than this"),
      number("balance.height_m", 0.03, 0.0, 1.0, "m", "balance.ok: largest torso height error"),
      number("balance.slip_m", 0.01, 0.0, 1.0, "m", "balance.ok: largest foot slip"),
      number("balance.foot_tilt_deg", 2.0, 0.0, 90.0, "deg", "balance.ok: largest foot tilt"),
      number("balance.contact_height_m", 0.005, 1e-4, 0.1, "m", "a toe/heel point below this is in contact"),
      flag("output.timeseries", true, "write <case>/timeseries.csv (or .npy: output.timeseries_format)"),
      choice("output.timeseries_format", "csv", {"csv", "npy"},
             "csv: text, shortest round-trip numbers; npy: NumPy structured array, a float64 field per column (same "
             "numbers, bit for bit)"),
      integer("output.decimate", 10, 1, 1e6, "every n-th tick in the time series"),
      {.key = "cases.controllers", .type = KeyType::kStrings,
       .description = "controllers run, in this order (cases: controllers x robot.payloads_kg)",
       .default_note = "every [controller.*] table, in file order", .min_items = 1, .distinct = true},
      {.key = "analysis.loop_joints", .type = KeyType::kStrings,
       .def = std::vector<std::string>{"l_ankle", "r_ankle", "l_knee", "r_knee", "l_hip_pitch", "r_hip_pitch",
                                       "l_hip_roll", "r_hip_roll"},
       .description = "sine_push: joints whose tau_LL over q_des - q loops are reported (Fig. 8); default: the robot.joints "
                      "of both ankles, knees, hip pitches and hip rolls"},
      text("analysis.hip_pitch_joint", "l_hip_pitch", "torso_pitch_impulse: joint of overshoot_hip_pitch (default: robot.joints.left_hip_pitch)"),
      text("analysis.knee_joint", "l_knee", "torso_pitch_impulse: joint of overshoot_knee (default: robot.joints.left_knee)"),
  };
}

std::vector<KeySpec> controller() {
  return {
      choice("controller.<name>.acceleration", "pd", {"pd", "phd"}, "acceleration-level law: PD (eq. 21) or PHD (eq. 23)"),
      leg("acc_k_per_s2", {100.0}, 0.0, 1e6, "1/s^2", "acceleration level: kp (PD) or k (PHD)"),
      leg("acc_b_per_s", {20.0}, 0.0, 1e5, "1/s", "acceleration level PD: kd (not read with match_to)"),
      leg("acc_beta", {0.6}, 0.0, 0.999, "", "acceleration level PHD: beta (zeta = beta/pi)"),
      leg("acc_n_radps2", {0.0}, 0.0, 1e6, "rad/s^2", "acceleration level PHD: n"),
      leg("acc_d_radps", {0.01}, 0.0, 1e3, "rad/s", "acceleration level PHD: d"),
      choice("controller.<name>.low_level", "pd", {"pd", "phd", "mass_dependent"},
             "low-level law of eq. 25: PD, PHD or the mass-dependent damping (eq. 3-6)"),
      leg("ll_k_Nm_per_rad", {100.0, 100.0, 100.0, 100.0, 20.0}, 0.0, 1e5, "N m/rad", "low level: stiffness",
          "> 0 for mass_dependent"),
      leg("ll_b_Nms_per_rad", {10.0, 10.0, 10.0, 10.0, 1.0}, 0.0, 1e4, "N m s/rad",
          "low level PD: damping (not read with match_to)"),
      leg("ll_beta", {0.6}, 0.0, 0.999, "", "low level PHD: beta"),
      leg("ll_n_Nm", {0.0}, 0.0, 1e4, "N m", "low level PHD: n"),
      leg("ll_d_radps", {0.01}, 0.0, 1e3, "rad/s", "low level PHD: d"),
      number("controller.<name>.ll_zeta", 0.2, 1e-3, 10.0, "", "mass_dependent: damping ratio of eq. 6"),
      {.key = "controller.<name>.match_to", .type = KeyType::kString,
       .description = "PD dampings from this PHD controller's zeta = beta/pi at M_jj(q0)",
       .default_note = "none: the PD dampings as given"},
      choice("controller.<name>.match_by", "inertia", {"inertia", "impulse_overshoot"},
             "with match_to: the inertia match, or it times one scale giving the PHD's impulse overshoot (Fig. 7)"),
  };
}

}  // namespace

const KeyTable& draco_keys() {
  static const KeyTable table = [] {
    std::vector<KeySpec> keys;
    for (auto part : {top_and_sim(), layout_keys(), wbc(), disturbance_and_checks(), controller(), media_keys(draco_media_defaults())}) {
      for (KeySpec& k : part) keys.push_back(std::move(k));
    }
    return KeyTable("draco", std::move(keys));
  }();
  return table;
}

}  // namespace phd::exp
