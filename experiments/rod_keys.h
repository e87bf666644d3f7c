// The rod experiment's keys (section III of the paper), declared once: the reader (rod_spec.cc), --set,
// RodSession::set, the GUI and `phdlab keys` read this table. Includes the [render] keys (media_keys.h).
#pragma once

#include "experiments/key_table.h"

namespace phd::exp {

const KeyTable& rod_keys();

}  // namespace phd::exp
