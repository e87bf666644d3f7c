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
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "experiments/experiment.h"
#include "experiments/key_table.h"
#include "render/scene.h"

namespace phd::exp {

class Session {
 public:
  virtual ~Session() = default;

  // The experiment.
  virtual const std::string& kind() const = 0;                // "rod", "draco"
  virtual const KeyTable& keys() const = 0;                   // the kind's key table
  virtual int num_cases() const = 0;
  virtual const std::string& case_name(int c) const = 0;      // "phd_m0.66kg"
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

  // Drawing: the scene as it stands now (render/scene.h).
  virtual render::Scene scene() const = 0;
};

// Opens every case of an experiment file (shipped name or path) with the options' overrides and
// seed. Throws InputError for bad input, before any case is built.
std::unique_ptr<Session> open_session(const std::string& name_or_path, const RunOptions& options);

}  // namespace phd::exp
