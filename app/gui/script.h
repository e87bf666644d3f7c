// SPDX-License-Identifier: BSD-3-Clause
// Scripted runs of the window (`phdlab gui EXP --script actions.toml`), for tests and demos: a list of
// steps done one per frame, in order, on the real window.
//
//   [[step]]
//   set = "controller.phd.beta"     # a key, with its value as TOML text (as --set takes it)
//   value = "0.2"
//   [[step]]
//   input = "sine"                  # a live input of the session (Session::inputs(): sine, impulse, ...)
//   args = { f_hz = 0.66, amplitude_Nm = 0.3 }   # optional: its arguments (defaults otherwise)
//   case = 1                        # optional: one case (0-based); every case when absent
//   [[step]]
//   match = "pd"                    # the "Match PD to PHD" button of a controller: PD's b = "match",
//                                   #   a PHD's k by eq. 26
//   [[step]]
//   wait = "identify"               # wait until a running "Identify" (press = "identify") is done,
//   timeout_s = 60                  #   at most timeout_s; the window keeps drawing meanwhile
//   [[step]]
//   press = "run_pause"             # a control by its script name (see controls.h; `phdlab gui --help`)
//   [[step]]
//   ticks = 1000                    # that many ticks of every case, at once (deterministic)
//   [[step]]
//   frames = 30                     # let 30 frames pass (the running simulation follows the clock)
//   [[step]]
//   wait_file = "go"                # wait until the file exists (a test's hand-shake), at most timeout_s
//   timeout_s = 30
//   [[step]]
//   screenshot = "view.png"         # PNG of the 3D view;  window_screenshot = "w.png": the whole window
//   width = 1280                    #   optional, with height: the view drawn offscreen at that size
//   height = 720
//   camera = "experiment"           #   optional: the experiment's camera at this time, not the mouse's
//   [[step]]
//   save = "mine.toml"              # "Save as experiment": the current settings as a file `phdlab run` takes
//   [[step]]
//   open = "rod_step"               # open another experiment, as the Open field or a dropped file does
//   [[step]]
//   state = "state.json"            # the live state (time, speed, cases' values and damping) as JSON
//   [[step]]
//   quit = true
//
// A script starts the window paused; only `ticks` and a pressed run_pause advance the simulation.
// Relative paths are relative to the working directory. A `set` the key table refuses is reported on
// stderr ("phdlab: gui script: step at line N: ... refused: why") and the script goes on; a wait that
// times out ends it. Either makes the window's exit status 2.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "app/gui/controls.h"

namespace phd::gui {

struct ScriptStep {
  enum class Kind { kSet, kInput, kMatch, kWaitIdentify, kPress, kTicks, kFrames, kWaitFile, kScreenshot, kWindowScreenshot, kState, kSave, kOpen, kQuit };
  Kind kind = Kind::kQuit;
  std::string key, value;     // kSet; kInput: key is the input's name; kMatch: the controller
  std::map<std::string, double> args;  // kInput
  int case_index = -1;        // kInput: -1 every case
  Action action{};            // kPress
  std::int64_t count = 0;     // kTicks, kFrames
  std::string path;           // kWaitFile, kScreenshot, kWindowScreenshot, kState, kSave, kOpen
  double timeout_s = 60.0;    // kWaitFile
  int width = 0, height = 0;  // kScreenshot: 0 = the view's size
  bool experiment_camera = false;  // kScreenshot: the session's camera instead of the view's
  int line = 0;               // in the script file, for messages
};

// Reads a script. Throws phd::InputError "<path>: step N (line L): ..." for a bad file or step.
std::vector<ScriptStep> read_script(const std::string& path);

}  // namespace phd::gui
