// SPDX-License-Identifier: BSD-3-Clause
// `phdlab_gui_fake gui [EXPERIMENT] [options]`: the real window (phd_gui) over the tests' FakeRodSession,
// so the window's tests run before the real sessions exist. Same options and exit statuses as `phdlab gui`.
#include <csignal>
#include <iostream>

#include "experiments/output.h"

#include "app/gui/gui_cli.h"
#include "physics/errors.h"
#include "tests/gui/fake_session.h"

int main(int argc, char** argv) {
  CLI::App app{"phdlab gui over a fake session (tests only)"};
  phd::gui::GuiOptions options;
  std::string seed;
  CLI::App* gui = app.add_subcommand("gui", "Open the window");
  phd::gui::add_gui_options(*gui, options, seed);
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "phdlab: " << e.what() << " (see phdlab --help)\n";
    return 2;
  }
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    std::signal(sig, [](int s) { phd::exp::interrupt_signal().store(s); });
  }
  try {
    return phd::gui::run_gui(options, [](const std::string& name, const phd::exp::RunOptions& run) {
      if (name != "rod_chirp" && name != "fake") throw phd::InputError(name + ": no such experiment (the fake opens rod_chirp)");
      auto s = std::make_unique<phd::test::FakeRodSession>();
      for (const std::string& o : run.overrides) {
        const auto eq = o.find('=');
        if (eq == std::string::npos) throw phd::InputError("--set " + o + ": expected KEY=VALUE");
        s->set(o.substr(0, eq), o.substr(eq + 1));
      }
      return s;
    });
  } catch (const phd::InputError& e) {
    std::cerr << "phdlab: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "phdlab: internal error: " << e.what() << "\n";
    return 1;
  }
}
