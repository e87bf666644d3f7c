// SPDX-License-Identifier: BSD-3-Clause
// The options of `phdlab gui`, declared once for the phdlab command line (app/cli.cc) and for test
// front ends that open the same window over another session.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "app/gui/gui_app.h"

namespace phd::gui {

// Adds EXPERIMENT, --set, --seed (text in `seed`, parsed by the caller), --script, --benchmark,
// --media-dir and --size to a (sub)command.
void add_gui_options(CLI::App& cmd, GuiOptions& options, std::string& seed);

}  // namespace phd::gui
