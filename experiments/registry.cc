// SPDX-License-Identifier: BSD-3-Clause
// The experiment kinds the application knows. Add a kind here when adding a runner.
#include <stdexcept>

#include "experiments/draco_experiment.h"
#include "experiments/draco_keys.h"
#include "experiments/draco_session.h"
#include "experiments/experiment.h"
#include "experiments/rod_experiment.h"
#include "experiments/rod_keys.h"
#include "experiments/rod_session.h"
#include "experiments/session.h"
#include "physics/errors.h"

namespace phd::exp {
namespace {

struct Entry {
  const char* kind;
  Runner runner;
  const KeyTable& (*keys)();
  std::unique_ptr<Session> (*open)(const std::string& path, const RunOptions& options);
};

constexpr Entry kRunners[] = {
    {"rod", &run_rod_experiment, &rod_keys, &open_rod_session},
    {"draco", &run_draco_experiment, &draco_keys, &open_draco_session},
};

const Entry& entry_for(const std::string& kind) {
  for (const Entry& e : kRunners) {
    if (kind == e.kind) return e;
  }
  throw std::logic_error("no experiment kind '" + kind + "'");
}

}  // namespace

Runner find_runner(const std::string& kind) {
  for (const Entry& e : kRunners) {
    if (kind == e.kind) return e.runner;
  }
  return nullptr;
}

std::vector<std::string> runner_kinds() {
  std::vector<std::string> out;
  for (const Entry& e : kRunners) out.emplace_back(e.kind);
  return out;
}

const KeyTable& key_table(const std::string& kind) { return entry_for(kind).keys(); }

std::string experiment_kind(const std::string& path) {
  Config c = Config::load_file(path);
  return c.get_choice("kind", runner_kinds());
}

std::unique_ptr<Session> open_session(const std::string& name_or_path, const RunOptions& options) {
  const std::string path = resolve_experiment(name_or_path);
  return entry_for(experiment_kind(path)).open(path, options);
}

}  // namespace phd::exp
