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

}  // namespace phd
