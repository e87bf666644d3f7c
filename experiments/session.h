// SPDX-License-Identifier: BSD-3-Clause
// A running experiment stepped tick by tick: the seam shared by the batch runner, the desktop app,
// sweeps and the Python module. MuJoCo-style: the model (spec, robot models) is built once when the
// session opens; the mutable state (worlds, controllers, filters, sensor noise) is stepped.
//
//   std::unique_ptr<Session> s = open_session("rod_chirp", options);  // every case of the file
//   s->step(1000);                                 // 1000 ticks of every case
//   s->set("controller.phd.beta", "0.2");          // checked by the key table; applies from the next tick
//   double tau = s->value(0, "tau_controller_Nm");  // the latest tick of case 0
//   render::Scene scene = s->scene();               // what the renderer draws now
//
// Cases are independent and stepped in case order, each with its own seed, so a session's numbers
// are those of `phdlab run` tick for tick. set() takes effect between two ticks (ros2_controllers'
// "new parameters at a safe point"); a key that cannot change while running (the URDF, dt) is refused
// with InputError saying to reset. Errors: InputError (bad key or value), SimulationError (diverged:
// the message names time, case and joint; the session stays at the failing tick).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "experiments/experiment.h"
#include "experiments/key_table.h"
#include "render/pick.h"
#include "render/scene.h"

namespace phd::exp {

// A live input of a session (Session::input): a disturbance or a change started now by a person or a
// script, on top of the experiment file; not part of resolved_toml(). Its arguments are numbers, each
// with a default and a closed range.
struct InputArg {
  std::string name;         // "f_hz", "amplitude_Nm": units in the names
  double def = 0.0;
  double min = 0.0, max = 0.0;
  std::string description;  // one line (a tooltip)
};
struct InputSpec {
  std::string name;         // "sine", "impulse", ...
  std::string description;  // one line
  std::vector<InputArg> args;
  // A setting kept per case (a slider showing case_parameter(c, args[0].name)), not a one-off event.
  bool per_case_setting = false;
  // Non-empty: args[0] is a choice, a whole index into these (its range 0 .. size - 1).
  std::vector<std::string> choices = {};
};

// The mouse perturbation of MuJoCo and Gazebo: a picked point of a link pulled toward a target by a
// critically damped spring, F = -k m_eff (x - x_target) - 2 sqrt(k) m_eff v, evaluated on every tick
// at the point's own position x and velocity v; m_eff is the mass the point carries (the session's).
struct LinkSpring {
  std::string link;                                        // a link of the case's robot
  Eigen::Vector3d point_link_m = Eigen::Vector3d::Zero();  // the picked point, in the link's frame
  Eigen::Vector3d target_world_m = Eigen::Vector3d::Zero();
  double stiffness_per_s2 = 100.0;                         // k [1/s^2]: F per metre per kilogram
};
// Where the held spring stands after the latest tick (for the arrow).
struct LinkSpringState {
  Eigen::Vector3d point_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_world_N = Eigen::Vector3d::Zero();
};

// A link under the mouse: which case, which link, and the point hit (world and link frames).
struct LinkPick {
  int case_index = -1;
  std::string link;
  Eigen::Vector3d point_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_link_m = Eigen::Vector3d::Zero();
  double distance_m = 0.0;  // along the ray
};

class Session {
 public:
  virtual ~Session() = default;

  // The experiment.
  virtual const std::string& kind() const = 0;                // "rod", "draco"
  virtual const KeyTable& keys() const = 0;                   // the kind's key table
  virtual int num_cases() const = 0;
  virtual const std::string& case_name(int c) const = 0;      // "phd_m0.66kg"
  virtual Eigen::Vector4d case_rgba(int c) const = 0;          // its colour, as in the run's figures
  virtual double dt_s() const = 0;
  virtual std::int64_t total_ticks() const = 0;               // the file's sim.duration_s in ticks

  // Stepping.
  virtual std::int64_t tick() const = 0;                      // ticks done since reset
  virtual double time_s() const = 0;                          // simulated time of the latest sample [s]
  bool done() const { return tick() >= total_ticks(); }
  virtual void step(std::int64_t n = 1) = 0;                  // n ticks of every case
  virtual void reset() = 0;                                   // t = 0, with the current parameters

  // The latest tick of each case: named values, units in the names ("q_rad", "tau_applied_Nm").
  virtual const std::vector<std::string>& channels() const = 0;
  virtual std::span<const double> sample(int c) const = 0;   // [channels().size()]
  double value(int c, const std::string& channel) const;     // throws std::out_of_range for a bad name

  // Parameters: key as in the experiment file, value as TOML text ("0.2", "[1.0, 2.0]", "pd").
  virtual void set(const std::string& key, const std::string& value) = 0;
  // The experiment as a file `phdlab run` accepts, with every change made by set().
  virtual std::string resolved_toml() const = 0;
  // "Save as experiment": resolved_toml() with the per-case settings (InputSpec::per_case_setting: the
  // rod's tip mass, DRACO's payload and controller) folded into the file's keys wherever the keys can
  // say them. The cases are the product of cases.controllers x a list of masses (robot.tip_masses_kg,
  // robot.payloads_kg), so element i of that list takes the live value only when every case of mass
  // index i carries the same one (a controller likewise for every case of its cases.controllers slot),
  // and the list stays distinct. Each setting it cannot express is left at the file's value and named
  // in one line appended to *not_saved (when given), e.g. "pd_m4.56kg's tip mass 6 kg:
  // robot.tip_masses_kg[1] is every controller's (move all its cases together)". Running the
  // text opens cases with the saved settings: its resolved keys are the text's own. The default (no
  // per-case settings): resolved_toml().
  virtual std::string settings_toml(std::vector<std::string>* not_saved = nullptr) const;

  // Drawing: the scene as it stands now (render/scene.h).
  virtual render::Scene scene() const = 0;

  // Live inputs (none by default). input() starts one now, on case c (-1: every case), with the given
  // arguments (missing ones take their defaults); it throws InputError for an unknown input or argument
  // or a value out of range, naming it and the range, and changes nothing then.
  virtual std::span<const InputSpec> inputs() const { return {}; }
  virtual void input(const std::string& name, const std::map<std::string, double>& args, int c = -1);
  // Named parameters of case c as they stand now ("k_Nm_per_rad", "b_Nms_per_rad", "J_kgm2",
  // "tip_mass_kg", ...): NaN for a name the session does not publish.
  virtual double case_parameter(int c, const std::string& name) const;
  // The mouse spring on case c (LinkSpring), held from the next tick until replaced or released
  // (nullopt); recorded as a disturbance. Sessions that take none throw InputError.
  virtual bool takes_link_springs() const { return false; }
  virtual void hold_link_spring(int c, const std::optional<LinkSpring>& spring);
  virtual std::optional<LinkSpringState> link_spring(int c) const { (void)c; return std::nullopt; }
  // The nearest moving link of any case that the ray (scene coordinates, as scene() draws) meets, or none.
  virtual std::optional<LinkPick> pick(const render::Ray& ray) const { (void)ray; return std::nullopt; }
  // Where each moving link of case c stands in the scene now (its frame's origin), by name.
  virtual std::vector<std::pair<std::string, Eigen::Vector3d>> link_origins(int c) const { (void)c; return {}; }
};

// The checked arguments of an input of `specs`: defaults filled, every value inside its range. Throws
// InputError "input 'sine': argument 'f_hz' ..." otherwise. Returns the spec.
const InputSpec& check_input(std::span<const InputSpec> specs, const std::string& name,
                             std::map<std::string, double>& args);

// settings_toml's folding of per-case values into a list key. file: the key's elements; case c
// belongs to element slot[c] and carries live[c] (values as TOML text, numbers by
// Config::format_number, so equal text is an equal value). Element i becomes its cases' value when
// every case of slot i carries the same one and no other element has it (the lists are distinct);
// the cases whose value is then not the saved one are returned in *unsaved with why: "shared" (the
// cases of that slot differ) or "twice" (another element holds the value).
struct UnsavedCase {
  int case_index = -1;
  bool twice = false;  // false: the cases of its slot carry different values
};
std::vector<std::string> fold_case_values(const std::vector<std::string>& file, const std::vector<int>& slot,
                                          const std::vector<std::string>& live, std::vector<UnsavedCase>* unsaved);
// A list of numbers as TOML text that reads back exactly, each element a float: "[0.66, 6.0]".
std::string toml_float_list(const std::vector<double>& values);

// Opens every case of an experiment file (shipped name or path) with the options' overrides and
// seed. Throws InputError for bad input, before any case is built.
std::unique_ptr<Session> open_session(const std::string& name_or_path, const RunOptions& options);

}  // namespace phd::exp
