// SPDX-License-Identifier: BSD-3-Clause
// The rod experiments (section III): chirp identification (Fig. 5), step and impulse responses,
// hardware-like conditions (Fig. 6). Cases are controllers x tip masses. The batch runner: every case
// simulated to the end (rod_session.h) through a recorder (rod_summary.h), analysed, written.
//
//   rod_spec.h     the file read through rod_keys() into a RodSpec
//   rod_session.h  one case as a steppable simulation; RodSession over every case of a file
//   rod_summary.h  recording, analysis, CSV files and summary.json
//   rod_media.h    figures, video and snapshots
#pragma once

#include <cstdint>

#include "experiments/experiment.h"
#include "experiments/rod_session.h"
#include "experiments/rod_spec.h"
#include "experiments/rod_summary.h"

namespace phd::exp {

// Peak memory a rod run needs [bytes] (an estimate): per case running at once (`running`) its full-rate
// signals and the FRF's transforms, per case what it keeps (FRF bins, cycles, figure series, frames).
std::uint64_t rod_memory_bytes(const RodSpec& spec, int running, bool figures, std::int64_t frames);

void run_rod_experiment(RunContext& ctx);

}  // namespace phd::exp
