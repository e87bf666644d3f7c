// SPDX-License-Identifier: BSD-3-Clause
// The phdlab command line. Exit statuses: 0 done, 1 internal error (a bug), 2 bad input (nothing written),
// 3 simulation failure (diverged; nothing written), 128 + N interrupted by signal N (130 Ctrl-C,
// 143 SIGTERM, 129 SIGHUP; nothing written).
//
//   phdlab list
//   phdlab keys EXPERIMENT
//   phdlab run EXPERIMENT [--out DIR] [--set key=value]... [--seed N] [--quiet]
//   phdlab gui [EXPERIMENT] [--set key=value]... [--script FILE] [--benchmark SECONDS]
#pragma once

namespace phd::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitSimulationFailed = 3;
inline constexpr int kExitMissingLibrary = 4;  // OSMesa or FFmpeg, loaded on first use, is not installed

int run_cli(int argc, char** argv);

}  // namespace phd::app
