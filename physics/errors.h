// SPDX-License-Identifier: BSD-3-Clause
// Error kinds shared by the whole application. The CLI maps them to exit statuses.
#pragma once

#include <stdexcept>
#include <string>

namespace phd {

// Bad user input (URDF, mesh, experiment file, command-line value). Exit status 2.
// The message is one line naming the file and the key or element, and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The simulation blew up (NaN, runaway energy) or could not continue. Exit status 3.
// The message names the simulated time and the joint.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A signal (Ctrl-C, SIGTERM, SIGHUP) asked the run to stop; nothing was written. Exit status 128 + signal.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal_number)
      : std::runtime_error("interrupted by signal " + std::to_string(signal_number) + "; nothing written"),
        signal_(signal_number) {}
  int signal_number() const { return signal_; }

 private:
  int signal_;
};

}  // namespace phd
