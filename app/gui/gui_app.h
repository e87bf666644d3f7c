// SPDX-License-Identifier: BSD-3-Clause
// `phdlab gui`: a running experiment in a Dear ImGui window (GLFW, OpenGL 3.3 core). The 3D view is
// render::SceneRenderer drawing the session's scene into the window's context; physics follows the
// wall clock (realtime_sync.h) and never holds up the drawing for more than a frame's budget; the
// panels edit the session's parameters through its key table; the plots show q, torque, the latest
// torque-displacement loop and the live damping ratio (eq. 14) per case.
//
//   GuiOptions o;  o.experiment = "rod_chirp";
//   return run_gui(o, &exp::open_session);
//
// Bad input (experiment, --set, script) throws phd::InputError before any window opens; no display
// throws phd::InputError too, naming `run`/`snapshot` and xvfb-run. Layout and window size are kept in
// $XDG_CONFIG_HOME/phdlab/imgui.ini (default ~/.config/phdlab/), never in the working directory.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "experiments/experiment.h"
#include "experiments/session.h"

namespace phd::gui {

struct GuiOptions {
  std::string experiment = "rod_chirp";   // shipped name or path
  exp::RunOptions run;                     // overrides (--set) and seed
  std::string script;                      // --script: steps done on the window (script.h); empty: none
  double benchmark_s = 0.0;                // --benchmark: run this many wall seconds at 1x, print figures, quit
  std::string media_dir = ".";             // where Ctrl+P screenshots and Ctrl+V videos go
  int width = 1280, height = 720;          // first window size [px] (imgui.ini remembers the last one)
};

using SessionOpener = std::function<std::unique_ptr<exp::Session>(const std::string&, const exp::RunOptions&)>;

// Runs the window until it is closed; returns the exit status (0). Throws InputError for bad input.
int run_gui(const GuiOptions& options, const SessionOpener& open);

// Where imgui.ini goes: $XDG_CONFIG_HOME/phdlab/imgui.ini, else $HOME/.config/phdlab/imgui.ini; empty
// when neither variable is set (layout then not kept).
std::string settings_path();

}  // namespace phd::gui
