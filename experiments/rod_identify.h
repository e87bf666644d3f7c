// SPDX-License-Identifier: BSD-3-Clause
// "Identify" (the desktop app's button): the chirp identification of a rod experiment's cases through
// the batch path (simulate_rod_case, analyse_rod_case: the FRF and the eq. 13 fit with its zeta), for the
// settings of a running session, meant for a worker thread: it touches no session, reports progress
// and stops when asked.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "experiments/analysis.h"

namespace phd::exp {

struct RodIdentifiedCase {
  std::string name;
  double inertia_kgm2 = 0.0;
  Frf frf;
  ComplexStiffnessFit fit;   // eq. 13; fit.zeta() the identified damping ratio
};

// resolved_toml: a rod experiment (Session::resolved_toml()), read as `phdlab run` reads it, with its
// excitation made the file's chirp when it is not one. source: its name in messages. progress(done,
// total) is called before each case and at the end; returning false cancels (the result is then
// empty). Throws InputError for a file that does not read, SimulationError when a case diverges.
std::vector<RodIdentifiedCase> identify_rod(const std::string& resolved_toml, const std::string& source,
                                            const std::function<bool(int done, int total)>& progress);

}  // namespace phd::exp
