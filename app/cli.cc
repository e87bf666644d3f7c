#include "app/cli.h"

#include <CLI/CLI.hpp>
#include <csignal>
#include <filesystem>
#include <unistd.h>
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
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);  // one value per --set, so `run --set a=1 rod_chirp` works
  CLI::Option* seed_opt = run->add_option("--seed", seed, "Random seed (sensor noise); overrides the file's seed");
  run->add_flag("--quiet", quiet, "No progress line on stderr");
  run->add_option("--jobs", options.jobs, "Cases run on this many threads (default: one per core); same results")
      ->check(CLI::Range(1, 256));
  bool no_figures = false;
  run->add_flag("--video", options.video, "Also write DIR/video.mp4 (frames at simulation time, [render] size and fps)");
  run->add_flag("--no-figures", no_figures, "Skip DIR/figures/*.png and *.svg");

  CLI::App* snap = app.add_subcommand("snapshot", "Render one frame of an experiment's scene at a simulation time");
  std::string snap_experiment;
  exp::RunOptions snap_options;
  double snap_time = 0.0;
  std::uint64_t snap_seed = 0;
  snap->add_option("EXPERIMENT", snap_experiment, "Shipped experiment name or path to a TOML file")->required();
  snap->add_option("--time", snap_time, "Simulation time of the frame [s]")->required();
  snap->add_option("--out", snap_options.snapshot_path, "PNG file to write")->required();
  snap->add_option("--set", snap_options.overrides, "Override a key of the experiment file")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  CLI::Option* snap_seed_opt = snap->add_option("--seed", snap_seed, "Random seed; overrides the file's seed");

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
      options.figures = !no_figures;
      const exp::RunOutcome outcome = exp::run_experiment(experiment, options);
      std::printf("%s\n", outcome.out_dir.c_str());
      return kExitOk;
    }
    if (snap->parsed()) {
      if (*snap_seed_opt) snap_options.seed = snap_seed;
      // Fail before simulating when the PNG cannot be written.
      const std::filesystem::path out(snap_options.snapshot_path);
      const std::filesystem::path dir = out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path();
      std::error_code ec;
      if (!std::filesystem::is_directory(dir, ec) || ::access(dir.c_str(), W_OK) != 0) {
        throw InputError(snap_options.snapshot_path + ": cannot write PNG: folder " + dir.string() +
                         " does not exist or is not writable");
      }
      snap_options.snapshot_time_s = snap_time;
      snap_options.write_outputs = false;
      snap_options.figures = false;
      snap_options.progress = false;
      exp::run_experiment(snap_experiment, snap_options);
      std::printf("%s\n", snap_options.snapshot_path.c_str());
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
