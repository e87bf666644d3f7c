// SPDX-License-Identifier: BSD-3-Clause
// The window's controls: one list of actions shared by the keyboard shortcuts, the buttons, the F1
// help overlay and scripted runs (`phdlab gui --script`), so a script presses exactly what a person does.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace phd::gui {

enum class Action {
  kRunPause,      // Space
  kStep1,         // Right
  kStep10,        // Shift+Right
  kReset,         // Backspace
  kSlower,        // -
  kFaster,        // =
  kScreenshot,    // Ctrl+P: PNG of the 3D view
  kRecord,        // Ctrl+V: start/stop an MP4 at simulation time
  kFollow,        // F: camera follows the rigs
  kResetCamera,   // Home
  kIdentify,      // I: chirp identification on a worker thread, Bode plot and eq. 13 fit
  kHelp,          // F1
  kQuit,          // Esc, Ctrl+Q
};

struct ControlInfo {
  Action action;
  std::string_view name;      // script name: "run_pause", "step", ...
  std::string_view shortcut;  // as shown to people: "Space", "Shift+Right"
  std::string_view what;      // one line for the help overlay
};

// Every action, in help order.
std::span<const ControlInfo> controls();
const ControlInfo& control(Action a);
// The action of a script name ("run_pause"), or none.
std::optional<Action> action_named(std::string_view name);

}  // namespace phd::gui
