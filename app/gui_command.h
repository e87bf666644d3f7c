// `phdlab gui`: the session opener the window gets from the command line.
#pragma once

#include <memory>
#include <string>

#include "experiments/experiment.h"
#include "experiments/session.h"

namespace phd::app {

// Opens the experiment (shipped name or path) as a session for the window. Until registry.cc's
// exp::open_session() covers every kind, rod files open through open_rod_session() and other kinds are
// refused with InputError naming the kind.
std::unique_ptr<exp::Session> open_gui_session(const std::string& name_or_path, const exp::RunOptions& options);

}  // namespace phd::app
