// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/gui_cli.h"

namespace phd::gui {

void add_gui_options(CLI::App& cmd, GuiOptions& o, std::string& seed) {
  cmd.add_option("EXPERIMENT", o.experiment, "Shipped experiment name or path to a TOML file (default rod_chirp)");
  cmd.add_option("--set", o.run.overrides, "Override a key of the experiment file: --set controller.phd.beta=0.3")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  cmd.add_option("--seed", seed, "Random seed (sensor noise); overrides the file's seed")->type_name("UINT");
  cmd.add_option("--script", o.script, "Do the steps of a TOML script on the window, then quit (for tests)")
      ->type_name("FILE");
  cmd.add_option("--benchmark", o.benchmark_s, "Run this many seconds at 1x, print frame rate and real-time factor")
      ->type_name("SECONDS")
      ->check(CLI::Range(0.1, 3600.0));
  cmd.add_option("--media-dir", o.media_dir, "Folder of Ctrl+P screenshots and Ctrl+V videos (default .)");
  cmd.add_option("--width", o.width, "First window width [px] (imgui.ini keeps the last size)")->check(CLI::Range(320, 8192));
  cmd.add_option("--height", o.height, "First window height [px]")->check(CLI::Range(240, 8192));
}

}  // namespace phd::gui
