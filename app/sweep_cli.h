// SPDX-License-Identifier: BSD-3-Clause
// `phdlab sweep plan|run|collect|submit`: the command-line face of experiments/sweep_*.h.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>

namespace phd::app {

struct SweepCli;  // the subcommands and their parsed options

// Adds `sweep` and its subcommands to the application.
std::shared_ptr<SweepCli> add_sweep_cli(CLI::App& app);
// True when `phdlab sweep ...` was given.
bool sweep_cli_parsed(const SweepCli& cli);
// Runs the parsed sweep command; returns the exit status. Throws InputError, Interrupted as `run` does.
int run_sweep_cli(SweepCli& cli);

}  // namespace phd::app
