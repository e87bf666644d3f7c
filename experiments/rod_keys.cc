// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/rod_keys.h"

#include <cmath>

#include "experiments/media_keys.h"

namespace phd::exp {
namespace {

using T = KeyType;

// Ranges: inside them a run produces an answer (a resonance the chirp can find, a finite FRF, loops to
// measure). The stiffness must be > 0 (k = 0 has no resonance: zeta is null); up to 1e9 N m/rad, where
// a law too stiff for dt diverges with exit 3 (an answer).
constexpr double kMinStiffness_Nm_per_rad = 1e-2, kMaxStiffness_Nm_per_rad = 1e9;

std::vector<KeySpec> top_and_sim_keys() {
  return {
      {.key = "name", .type = T::kName, .description = "experiment name (names the run folder)",
       .default_note = "the file's name without .toml"},
      {.key = "description", .type = T::kString, .def = std::string(), .description = "one line shown by `phdlab list`"},
      {.key = "kind", .type = T::kChoice, .choices = {"rod", "draco"}, .description = "experiment kind"},
      {.key = "seed", .type = T::kInteger, .def = std::int64_t{1}, .min = 0,
       .description = "random seed (sensor noise); case i uses seed * 1000 + i"},
      {.key = "sim.dt_s", .type = T::kNumber, .def = 1e-3, .min = 1e-6, .max = 1e-2, .unit = "s",
       .description = "control and physics step"},
      {.key = "sim.duration_s", .type = T::kNumber, .def = 60.0, .min = 1e-3, .max = 36000.0, .unit = "s",
       .description = "simulated time of every case"},
      {.key = "sim.gravity_mps2", .type = T::kNumber, .def = 9.81, .min = 0.0, .max = 100.0, .unit = "m/s^2",
       .description = "gravitational acceleration (along -z)"},
      {.key = "sim.engine", .type = T::kChoice, .def = std::string("bullet"), .choices = {"bullet", "rk4"},
       .description = "Bullet (Featherstone multibody) or the RK4 reference integrator of the same equation"},
      {.key = "robot.urdf", .type = T::kString, .def = std::string("assets/rod/rod.urdf"),
       .description = "the rig: any fixed-base URDF (robot.joint moves, the others are locked); relative: where --set gave "
                      "it, beside the file, then in the data folder",
       .range_note = "an existing URDF file"},
      {.key = "robot.tip_link", .type = T::kString, .def = std::string("tip"),
       .description = "the link whose mass is set per case", .range_note = "a link carried by robot.joint"},
      {.key = "robot.joint", .type = T::kString, .description = "the moving joint, by its URDF name",
       .default_note = "the URDF's only moving joint", .range_note = "a revolute or continuous joint, not a <mimic>"},
      {.key = "robot.locked_positions_rad.<name>", .type = T::kNumber, .unit = "rad (m for a prismatic joint)",
       .description = "position at which the moving joint <name> (not robot.joint) is locked; a <mimic> joint follows its master",
       .default_note = "0 clamped into the joint's limits", .range_note = "inside the joint's <limit>"},
      {.key = "robot.repair_inertia", .type = T::kBool, .def = false,
       .description = "replace an unphysical <inertia> of a moving link by the nearest physical tensor (a warning per link)"},
      {.key = "robot.package_path", .type = T::kStrings, .def = std::vector<std::string>{},
       .description = "folders searched for package://<name>/ before $PHDLAB_PACKAGE_PATH, $ROS_PACKAGE_PATH and the URDF's folders",
       .range_note = "folders (relative: to the experiment file, or to where --set gave them)", .min_items = 0},
      {.key = "robot.tip_masses_kg", .type = T::kNumbers, .def = std::vector<double>{0.66, 4.56}, .min = 1e-3,
       .max = 100.0, .unit = "kg", .description = "tip masses: one case per controller and mass (0.66 kg: J = 0.190 kg m^2)",
       .min_items = 1, .distinct = true},
  };
}

std::vector<KeySpec> reference_and_excitation_keys() {
  return {
      {.key = "reference.type", .type = T::kChoice, .def = std::string("constant"), .choices = {"constant", "step"},
       .description = "set point: constant q_des, or a step of step_rad at step_time_s"},
      {.key = "reference.q_des_rad", .type = T::kNumber, .def = 0.0, .min = -M_PI, .max = M_PI, .unit = "rad",
       .description = "set point (0: rod horizontal, gravity loads the joint fully)"},
      {.key = "reference.step_rad", .type = T::kNumber, .def = 0.1, .min = -1.0, .max = 1.0, .unit = "rad",
       .description = "size of the set-point step (type = \"step\")"},
      {.key = "reference.step_time_s", .type = T::kNumber, .def = 0.5, .min = 0.0, .unit = "s",
       .description = "time of the step (type = \"step\")", .range_note = "<= sim.duration_s"},
      {.key = "excitation.type", .type = T::kChoice, .def = std::string("chirp"), .choices = {"chirp", "impulse", "none"},
       .description = "disturbance torque: exponential chirp (eq. 12), torque impulse, or none"},
      {.key = "excitation.f0_hz", .type = T::kNumber, .def = 0.05, .min = 1e-4, .unit = "Hz",
       .description = "chirp start frequency (eq. 12)", .range_note = "<= 0.5 / sim.dt_s"},
      {.key = "excitation.f1_hz", .type = T::kNumber, .def = 5.0, .min = 1e-4, .unit = "Hz",
       .description = "chirp end frequency (eq. 12)", .range_note = "> excitation.f0_hz; <= 0.5 / sim.dt_s"},
      {.key = "excitation.amplitude_Nm", .type = T::kNumber, .def = 0.5, .min = 1e-6, .max = 1e4, .unit = "N m",
       .description = "chirp torque amplitude (> 0: the FRF divides by its spectrum)"},
      {.key = "excitation.start_s", .type = T::kNumber, .def = 0.0, .min = 0.0, .unit = "s",
       .description = "chirp start time", .range_note = "<= sim.duration_s"},
      {.key = "excitation.duration_s", .type = T::kNumber, .min = 1e-3, .unit = "s", .description = "chirp length",
       .default_note = "sim.duration_s - excitation.start_s", .range_note = "<= sim.duration_s - excitation.start_s"},
      {.key = "excitation.impulse_Nms", .type = T::kNumber, .def = 0.05, .min = -100.0, .max = 100.0, .unit = "N m s",
       .description = "torque impulse (type = \"impulse\"): a rectangular pulse of this area",
       .range_note = "non-zero with type = \"impulse\""},
      {.key = "excitation.time_s", .type = T::kNumber, .def = 0.5, .min = 0.0, .unit = "s",
       .description = "start of the impulse", .range_note = "<= sim.duration_s"},
      {.key = "excitation.width_s", .type = T::kNumber, .def = 0.01, .min = 0.0, .min_open = true, .unit = "s",
       .description = "width of the impulse", .range_note = ">= sim.dt_s; <= sim.duration_s"},
  };
}

std::vector<KeySpec> plant_keys() {
  return {
      {.key = "gravity_compensation.enabled", .type = T::kBool, .def = true,
       .description = "add -tau_g,predicted(q_meas) to the torque (eq. 11)"},
      {.key = "gravity_compensation.mass_error", .type = T::kNumber, .def = 0.0, .min = -1.0, .max = 10.0,
       .description = "relative error of the predicted tip mass (0: updated with the mass, as in the paper)"},
      {.key = "sensor.q_noise_rad", .type = T::kNumber, .def = 0.0, .min = 0.0, .max = 1.0, .unit = "rad",
       .description = "encoder noise (1 sigma)"},
      {.key = "sensor.q_quantum_rad", .type = T::kNumber, .def = 0.0, .min = 0.0, .max = 1.0, .unit = "rad",
       .description = "encoder resolution (0: none; 14 bits: 3.835e-4)"},
      {.key = "sensor.qd_noise_rad_s", .type = T::kNumber, .def = 0.0, .min = 0.0, .max = 100.0, .unit = "rad/s",
       .description = "velocity noise (1 sigma)"},
      {.key = "filter.velocity", .type = T::kBool, .def = false,
       .description = "second-order low-pass on the measured velocity (section III-B)"},
      {.key = "filter.torque", .type = T::kBool, .def = false, .description = "the same low-pass on the controller torque"},
      {.key = "filter.cutoff_rad_s", .type = T::kNumber, .def = 120.0, .min = 1e-3, .unit = "rad/s",
       .description = "low-pass cut-off", .range_note = "<= 0.999 pi / sim.dt_s"},
      {.key = "filter.damping", .type = T::kNumber, .def = 0.7071067811865476, .min = 1e-3, .max = 10.0,
       .description = "low-pass damping ratio"},
      {.key = "actuator.torque_limit_Nm", .type = T::kNumber, .def = 0.0, .min = 0.0, .max = 1e6, .unit = "N m",
       .description = "applied torque clamped to +-limit (0: unlimited)"},
  };
}

std::vector<KeySpec> controller_keys() {
  return {
      {.key = "cases.controllers", .type = T::kStrings, .description = "the controllers run, one case per tip mass each",
       .default_note = "every [controller.<name>] table", .range_note = "names of [controller.<name>] tables",
       .min_items = 1, .distinct = true},
      {.key = "controller.<name>.type", .type = T::kChoice, .choices = {"pd", "phd", "hyperbola", "reid"},
       .description = "law: PD, PHD (eq. 10), hyperbola (eq. 7), Reid (eq. 8)",
       .default_note = "the table's name when it is a law's, else required"},
      {.key = "controller.<name>.k", .type = T::kNumber, .def = 20.0, .min = kMinStiffness_Nm_per_rad,
       .max = kMaxStiffness_Nm_per_rad, .unit = "N m/rad", .description = "stiffness (PHD with stiffness = \"k\")"},
      {.key = "controller.<name>.b", .type = T::kNumberOrChoice, .def = std::string("match"), .min = 0.0, .max = 1e4,
       .choices = {"match"}, .unit = "N m s/rad",
       .description = "PD damping, or \"match\": FRF magnitude synced to match_to at the first tip mass"},
      {.key = "controller.<name>.match_to", .type = T::kString, .def = std::string("phd"),
       .description = "PD with b = \"match\": the controller matched", .range_note = "a listed controller with a fixed law"},
      {.key = "controller.<name>.stiffness", .type = T::kChoice, .def = std::string("k"), .choices = {"k", "matched"},
       .description = "PHD: k as given, or \"matched\": k = k_PD / (1 - beta) (eq. 26)"},
      {.key = "controller.<name>.matched_to", .type = T::kString, .def = std::string("pd"),
       .description = "PHD with stiffness = \"matched\": the PD controller giving k_PD",
       .range_note = "a PD controller of the file"},
      {.key = "controller.<name>.beta", .type = T::kNumber, .def = 0.3, .min = 0.0, .max = 1.0, .max_open = true,
       .description = "PHD/hyperbola hysteretic damping (eq. 10; zeta = beta / pi)"},
      {.key = "controller.<name>.epsilon", .type = T::kNumber, .min = 0.0, .max = 1.0, .min_open = true,
       .description = "PHD/hyperbola: instead of beta, beta = (1 - epsilon) / (1 + epsilon) (epsilon <= 0: beta >= 1)",
       .default_note = "none (beta is used)"},
      {.key = "controller.<name>.n", .type = T::kNumber, .def = 0.0, .min = 0.0, .max = 1e4, .unit = "N m",
       .description = "PHD torque offset keeping the torque away from a singular value (eq. 10)"},
      {.key = "controller.<name>.d", .type = T::kNumber, .def = 1e-3, .min = 0.0, .max = 1e3, .unit = "rad/s",
       .description = "PHD velocity smoothing (eq. 10): large d linearises the low-frequency behaviour"},
      {.key = "controller.<name>.lambda", .type = T::kNumber, .def = 0.0, .min = 0.0, .max = 1e4, .unit = "N^2 m^2",
       .description = "hyperbola smoothing (eq. 7)"},
      {.key = "controller.<name>.eta", .type = T::kNumber, .def = 0.6 / M_PI, .min = 0.0, .max = 2.0 / M_PI,
       .max_open = true, .description = "Reid's loss factor (eq. 8; zeta = eta / 2)"},
  };
}

std::vector<KeySpec> analysis_and_output_keys() {
  return {
      {.key = "analysis.fit_band_hz", .type = T::kNumbers, .def = std::vector<double>{0.1, 4.0}, .min = 1e-4, .unit = "Hz",
       .description = "band of the eq. 13 fit [f_lo, f_hi]",
       .range_note = "f_lo < f_hi <= 0.5 / sim.dt_s; >= 8 FRF bins (1 / sim.duration_s apart)", .min_items = 2,
       .max_items = 2},
      {.key = "analysis.loop_band", .type = T::kNumber, .def = 0.15, .min = 0.01, .max = 0.9,
       .description = "cycles within +-this fraction of the resonance enter zeta_loop (eq. 14)"},
      {.key = "analysis.loop_frequencies_hz", .type = T::kNumbers, .def = std::vector<double>{0.2, 4.0}, .min = 1e-4,
       .unit = "Hz", .description = "extra single loops written (Fig. 6 d, f)",
       .range_note = "in [excitation.f0_hz, excitation.f1_hz] with a chirp, else <= 0.5 / sim.dt_s", .min_items = 0},
      {.key = "output.timeseries", .type = T::kBool, .def = true, .description = "write <case>/timeseries.csv (or .npy: output.timeseries_format)"},
      {.key = "output.timeseries_format", .type = T::kChoice, .def = std::string("csv"), .choices = {"csv", "npy"},
       .description = "csv: text, shortest round-trip numbers; npy: NumPy structured array, a float64 field per "
                      "column (same numbers, bit for bit)"},
      {.key = "output.decimate", .type = T::kInteger, .def = std::int64_t{1}, .min = 1, .max = 1e6,
       .description = "the time series keeps every n-th tick"},
  };
}

}  // namespace

MediaDefaults rod_media_defaults() { return MediaDefaults{}; }

const KeyTable& rod_keys() {
  static const KeyTable table = [] {
    std::vector<KeySpec> keys;
    for (auto part : {top_and_sim_keys(), reference_and_excitation_keys(), plant_keys(), controller_keys(),
                      analysis_and_output_keys(), media_keys(rod_media_defaults())}) {
      keys.insert(keys.end(), part.begin(), part.end());
    }
    return KeyTable("rod", std::move(keys));
  }();
  return table;
}

}  // namespace phd::exp
