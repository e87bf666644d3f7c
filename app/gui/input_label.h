// SPDX-License-Identifier: BSD-3-Clause
// The visible name of a live input's argument in the inputs panel: its name without the unit suffix,
// words apart, then the unit its description gives in brackets ("impulse_Nms", "... [N m s]" ->
// "impulse [N m s]"; "f0_hz", "start frequency [Hz]" -> "f0 [Hz]").
#pragma once

#include <string>

#include "experiments/session.h"

namespace phd::gui {

std::string input_arg_label(const exp::InputArg& arg);

}  // namespace phd::gui
