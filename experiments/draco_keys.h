// SPDX-License-Identifier: BSD-3-Clause
// The keys of a DRACO experiment file (kind = "draco"): one declaration each, with default, range or
// choices, unit and description. read_draco_spec (draco_spec.cc) reads through this table, so a range
// is checked in one place; `phdlab keys draco_stand`, --set and DracoSession::set read it too.
// The [render] keys are the ones shared with the rod kind (media_keys.h), with DRACO's defaults.
#pragma once

#include "experiments/key_table.h"

namespace phd::exp {

const KeyTable& draco_keys();

}  // namespace phd::exp
