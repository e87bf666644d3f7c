// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/controls.h"

#include <array>
#include <stdexcept>

namespace phd::gui {
namespace {

constexpr std::array<ControlInfo, 13> kControls = {{
    {Action::kRunPause, "run_pause", "Space", "run / pause the simulation"},
    {Action::kStep1, "step", "Right", "one tick (pauses)"},
    {Action::kStep10, "step10", "Shift+Right", "ten ticks (pauses)"},
    {Action::kReset, "reset", "Backspace", "back to t = 0 with the current parameters"},
    {Action::kSlower, "slower", "-", "half the speed (down to 1/16x)"},
    {Action::kFaster, "faster", "=", "double the speed (up to 16x, then as fast as possible)"},
    {Action::kScreenshot, "screenshot", "Ctrl+P", "PNG of the 3D view"},
    {Action::kRecord, "record", "Ctrl+V", "start / stop an MP4 of the 3D view at simulation time"},
    {Action::kFollow, "follow", "F", "camera follows the rigs on / off"},
    {Action::kResetCamera, "reset_camera", "Home", "back to the experiment's camera"},
    {Action::kIdentify, "identify", "I", "identify the current parameters (chirp, Bode plot, eq. 13 fit) on a worker thread"},
    {Action::kHelp, "help", "F1", "this help"},
    {Action::kQuit, "quit", "Esc, Ctrl+Q", "quit (a recording is finished first)"},
}};

}  // namespace

std::span<const ControlInfo> controls() { return kControls; }

const ControlInfo& control(Action a) {
  for (const ControlInfo& c : kControls)
    if (c.action == a) return c;
  throw std::logic_error("control: unknown action");
}

std::optional<Action> action_named(std::string_view name) {
  for (const ControlInfo& c : kControls)
    if (c.name == name) return c.action;
  return std::nullopt;
}

}  // namespace phd::gui
