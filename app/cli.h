// The phdlab command line. Exit statuses: 0 done, 2 bad input, 3 simulation failure.
//
//   phdlab list
//   phdlab run EXPERIMENT [--out DIR] [--set key=value]... [--seed N] [--quiet]
#pragma once

namespace phd::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitSimulationFailed = 3;

int run_cli(int argc, char** argv);

}  // namespace phd::app
