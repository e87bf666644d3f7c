#include "app/cli.h"

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "experiments/experiment.h"
#include "physics/errors.h"

namespace phd::app {
namespace {

// First SIGINT/SIGTERM: ask the run to stop cleanly (it removes its partial outputs). A second one
// terminates at once, should a long step not poll the flag.
void on_signal(int sig) {
  exp::interrupt_flag().store(true);
  std::signal(sig, SIG_DFL);
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"PHD Lab: Proportional-and-Hysteretic-Damping impedance control experiments"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every subcommand");

  CLI::App* list = app.add_subcommand("list", "List the shipped experiments with a one-line description");

  CLI::App* run = app.add_subcommand("run", "Run an experiment and write its results");
  std::string experiment;
  exp::RunOptions options;
  std::uint64_t seed = 0;
  bool quiet = false;
  run->add_option("EXPERIMENT", experiment, "Shipped experiment name (see `phdlab list`) or path to a TOML file")
      ->required();
  run->add_option("--out", options.out_dir, "Output directory (default runs/<experiment>-<timestamp>)");
  run->add_option("--set", options.overrides, "Override a key of the experiment file: --set controller.phd.beta=0.3")
      ->type_name("KEY=VALUE");
  CLI::Option* seed_opt = run->add_option("--seed", seed, "Random seed (sensor noise); overrides the file's seed");
  run->add_flag("--quiet", quiet, "No progress line on stderr");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "phdlab: " << e.what() << " (see phdlab --help)\n";
    return kExitBadInput;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    if (list->parsed()) {
      for (const auto& e : exp::list_experiments()) std::printf("%-22s %s\n", e.name.c_str(), e.description.c_str());
      return kExitOk;
    }
    if (run->parsed()) {
      if (*seed_opt) options.seed = seed;
      options.progress = !quiet;
      const exp::RunOutcome outcome = exp::run_experiment(experiment, options);
      std::printf("%s\n", outcome.out_dir.c_str());
      return kExitOk;
    }
  } catch (const InputError& e) {
    std::cerr << "phdlab: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const SimulationError& e) {
    std::cerr << "phdlab: simulation failed: " << e.what() << "\n";
    return kExitSimulationFailed;
  } catch (const std::exception& e) {
    std::cerr << "phdlab: internal error: " << e.what() << "\n";
    return 1;
  }
  return kExitBadInput;
}

}  // namespace phd::app
