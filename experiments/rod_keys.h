// SPDX-License-Identifier: BSD-3-Clause
// The rod experiment's keys (section III of the paper), declared once: the reader (rod_spec.cc), --set,
// RodSession::set, the GUI and `phdlab keys` read this table. Includes the [render] keys (media_keys.h).
#pragma once

#include "experiments/key_table.h"
#include "experiments/media_keys.h"

namespace phd::exp {

const KeyTable& rod_keys();
// The rod's [render] defaults (arrow per N m of chirp torque, rigs 0.8 m apart, camera on the tip).
MediaDefaults rod_media_defaults();

}  // namespace phd::exp
