// SPDX-License-Identifier: BSD-3-Clause
#include "app/cli.h"

#include <CLI/CLI.hpp>
#include <charconv>
#include <csignal>
#include <filesystem>
#include <unistd.h>
#include <cstdio>
#include <iostream>

#include "app/gui/gui_cli.h"
#include "experiments/build_info.h"
#include "experiments/config.h"
#include "app/sweep_cli.h"
#include "experiments/experiment.h"
#include "experiments/session.h"
#include "experiments/sweep_spec.h"
#include "physics/errors.h"
#include "physics/output_file.h"
#include "render/dynamic_library.h"

namespace phd::app {
namespace {

// First SIGINT/SIGTERM/SIGHUP: ask the run to stop cleanly (it removes its partial outputs). A second
// one terminates at once, should a long step not poll the flag; the next run to that folder then
// removes what was left.
void on_signal(int sig) {
  int none = 0;
  exp::interrupt_signal().compare_exchange_strong(none, sig);
  std::signal(sig, SIG_DFL);
}

// A simulation that blows up is nearly always one of these.
constexpr const char* kDivergenceHint =
    " (usually gains too stiff for the time step, or sim.dt_s too large: lower the gains or dt)";

int report_interrupted(int sig) {
  std::cerr << "phdlab: interrupted by " << (sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : sig == SIGHUP ? "SIGHUP" : "a signal")
            << "; nothing written\n";
  return 128 + sig;
}

// The summary's per-case warnings (numbers the run could not measure well, and why), one line each.
void print_case_warnings(const nlohmann::json& summary) {
  if (!summary.contains("cases")) return;
  for (const auto& c : summary["cases"]) {
    if (!c.contains("warnings")) continue;
    for (const auto& w : c["warnings"]) {
      std::fprintf(stderr, "phdlab: warning: %s: %s\n", c.value("name", std::string("?")).c_str(),
                   w.get<std::string>().c_str());
    }
  }
}

// --seed as given: a negative or non-integer value is refused here, naming the option.
std::uint64_t parse_seed(const std::string& text) {
  std::int64_t v = -1;  // the file's seed key holds the same range (a TOML integer >= 0)
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end || v < 0) {
    throw InputError("--seed: expected an integer in [0, 2^63), got '" + text + "'");
  }
  return static_cast<std::uint64_t>(v);
}

// `phdlab --version`: "phdlab 0.1.0 (commit <hash>)", then where the shipped experiments are read from.
std::string version_text() {
  return "phdlab " + exp::program_version() + " (commit " + exp::program_commit() + ")\ndata: " + exp::data_dir();
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"PHD Lab: Proportional-and-Hysteretic-Damping impedance control experiments"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every subcommand");
  app.set_version_flag("--version", [] { return version_text(); }, "Print the version, the git commit and the data folder");

  CLI::App* list = app.add_subcommand("list", "List the shipped experiments with a one-line description");

  CLI::App* run = app.add_subcommand("run", "Run an experiment and write its results");
  std::string experiment;
  exp::RunOptions options;
  std::string seed;
  bool quiet = false;
  run->add_option("EXPERIMENT", experiment, "Shipped experiment name (see `phdlab list`) or path to a TOML file")
      ->required();
  CLI::Option* out_opt =
      run->add_option("--out", options.out_dir, "Output directory (default runs/<experiment>-<timestamp>)");
  run->add_option("--set", options.overrides, "Override a key of the experiment file: --set controller.phd.beta=0.3")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);  // one value per --set, so `run --set a=1 rod_chirp` works
  CLI::Option* seed_opt = run->add_option("--seed", seed, "Random seed (sensor noise); overrides the file's seed")
                              ->type_name("UINT");
  run->add_flag("--quiet", quiet, "No progress line on stderr");
  run->add_option("--jobs", options.jobs, "Cases run on this many threads (default: one per core); same results")
      ->check(CLI::Range(1, 256));
  bool no_figures = false;
  run->add_flag("--video", options.video, "Also write DIR/video.mp4 (frames at simulation time, [render] size and fps)");
  run->add_flag("--no-figures", no_figures, "Skip DIR/figures/*.png and *.svg");

  CLI::App* keys = app.add_subcommand("keys", "Print every key of an experiment's kind: type, default, range, unit, description");
  std::string keys_experiment;
  keys->add_option("EXPERIMENT", keys_experiment, "Shipped experiment name or path to a TOML file")->required();

  CLI::App* snap = app.add_subcommand("snapshot", "Render one frame of an experiment's scene at a simulation time");
  std::string snap_experiment;
  exp::RunOptions snap_options;
  double snap_time = 0.0;
  std::string snap_seed;
  snap->add_option("EXPERIMENT", snap_experiment, "Shipped experiment name or path to a TOML file")->required();
  snap->add_option("--time", snap_time, "Simulation time of the frame [s]")->required();
  snap->add_option("--out", snap_options.snapshot_path, "PNG file to write")->required();
  snap->add_option("--set", snap_options.overrides, "Override a key of the experiment file")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  CLI::Option* snap_seed_opt =
      snap->add_option("--seed", snap_seed, "Random seed; overrides the file's seed")->type_name("UINT");

  CLI::App* gui_cmd = app.add_subcommand("gui", "Open an experiment live in a window (GLFW + Dear ImGui); F1 lists the shortcuts");
  gui::GuiOptions gui_options;
  std::string gui_seed;
  gui::add_gui_options(*gui_cmd, gui_options, gui_seed);

  const std::shared_ptr<SweepCli> sweep_cmd = add_sweep_cli(app);  // app/sweep_cli.cc

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "phdlab: " << e.what() << " (see phdlab --help)\n";
    return kExitBadInput;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);
  try {
    if (list->parsed()) {
      for (const auto& e : exp::list_experiments()) std::printf("%-22s %s\n", e.name.c_str(), e.description.c_str());
      return kExitOk;
    }
    if (keys->parsed()) {
      std::string path = exp::resolve_experiment(keys_experiment);
      std::string sweep_note;
      if (exp::Config::load_file(path).get_string("kind", std::string()) == "sweep") {  // its axes and [set] take its base's keys
        sweep_note = "# " + path + " is a sweep: its [set] and axes take the keys of its base, " + exp::sweep_base(path) + ".\n";
        path = exp::sweep_base(path);
      }
      const std::string kind = exp::experiment_kind(path);
      std::printf("%s# Keys of %s experiments (kind = \"%s\", e.g. %s). A segment <name> stands for any table name.\n%s",
                  sweep_note.c_str(), kind.c_str(), kind.c_str(), path.c_str(), exp::key_table(kind).to_text().c_str());
      return kExitOk;
    }
    if (run->parsed()) {
      if (*seed_opt) options.seed = parse_seed(seed);
      if (*out_opt && options.out_dir.empty()) throw InputError("--out: expected a folder path, got an empty string");
      options.progress = !quiet;
      options.figures = !no_figures;
      const exp::RunOutcome outcome = exp::run_experiment(experiment, options);
      print_case_warnings(outcome.summary);
      std::printf("%s\n", outcome.out_dir.c_str());
      return kExitOk;
    }
    if (sweep_cli_parsed(*sweep_cmd)) return run_sweep_cli(*sweep_cmd);
    if (gui_cmd->parsed()) {
      if (!gui_seed.empty()) gui_options.run.seed = parse_seed(gui_seed);
      return gui::run_gui(gui_options, &exp::open_session);
    }
    if (snap->parsed()) {
      if (*snap_seed_opt) snap_options.seed = parse_seed(snap_seed);
      // Fail before simulating when the PNG cannot be written (or would replace a non-file).
      check_output_target(snap_options.snapshot_path, "--out");
      snap_options.snapshot_time_s = snap_time;
      snap_options.write_outputs = false;
      snap_options.figures = false;
      snap_options.progress = false;
      exp::run_experiment(snap_experiment, snap_options);
      std::printf("%s\n", snap_options.snapshot_path.c_str());
      return kExitOk;
    }
  } catch (const Interrupted& e) {
    return report_interrupted(e.signal_number());
  } catch (const InputError& e) {
    if (const int sig = exp::interrupt_signal().load()) return report_interrupted(sig);
    std::cerr << "phdlab: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const SimulationError& e) {
    if (const int sig = exp::interrupt_signal().load()) return report_interrupted(sig);
    std::cerr << "phdlab: simulation failed: " << e.what() << kDivergenceHint << "\n";
    return kExitSimulationFailed;
  } catch (const render::MissingLibraryError& e) {
    // Not a bug: OSMesa or FFmpeg (loaded when a run first draws or encodes) is not installed.
    if (const int sig = exp::interrupt_signal().load()) return report_interrupted(sig);
    std::cerr << "phdlab: error: " << e.what() << "\n";
    return kExitMissingLibrary;
  } catch (const std::exception& e) {
    if (const int sig = exp::interrupt_signal().load()) return report_interrupted(sig);
    std::cerr << "phdlab: internal error: " << e.what() << "\n";
    return 1;
  }
  return kExitBadInput;
}

}  // namespace phd::app
