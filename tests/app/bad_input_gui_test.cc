// SPDX-License-Identifier: BSD-3-Clause
// `phdlab gui` refuses bad input and a missing display with one line and exit 2, before any window
// opens (issue 13, section 2); nothing is created in the working folder. Run without a display, so a
// case that wrongly got as far as the window would fail with the display message instead.
#include <gtest/gtest.h>

#include "tests/app/cli_harness.h"

namespace phd::test {
namespace {

const std::string kNoDisplay = "DISPLAY= WAYLAND_DISPLAY= XDG_CONFIG_HOME=cfg";  // empty: no display

TEST(BadInputGui, RefusedBeforeAnyWindow) {
  const std::vector<BadInput> cases = {
      {"gui_missing_file", "gui missing.toml", 2, {"missing.toml"}, {}, kNoDisplay},
      {"gui_bad_set_range", "gui rod_chirp --set controller.phd.beta=2", 2, {"controller.phd.beta", "[0, 1)"}, {}, kNoDisplay},
      {"gui_bad_set_key", "gui rod_chirp --set controller.phd.nope=1", 2, {"controller.phd.nope"}, {}, kNoDisplay},
      {"gui_bad_set_form", "gui --set beta", 2, {"beta"}, {}, kNoDisplay},
      {"gui_bad_seed", "gui --seed -3", 2, {"--seed"}, {}, kNoDisplay},
      {"gui_missing_script", "gui --script nope.toml", 2, {"nope.toml"}, {}, kNoDisplay},
      {"gui_bad_script", "gui --script s.toml", 2, {"s.toml", "step 1", "unknown control 'fly'"},
       [](const fs::path& d) { write_file(d / "s.toml", "[[step]]\npress = \"fly\"\n"); }, kNoDisplay},
      {"gui_bad_benchmark", "gui --benchmark 0", 2, {"--benchmark"}, {}, kNoDisplay},
      {"gui_no_display", "gui rod_chirp", 2, {"no display", "phdlab run", "xvfb-run"}, {}, kNoDisplay},
  };
  for (const BadInput& c : cases) expect_refused(c);
}

}  // namespace
}  // namespace phd::test
