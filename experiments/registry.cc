// The experiment kinds the application knows. Add a kind here when adding a runner.
#include "experiments/experiment.h"
#include "experiments/draco_experiment.h"
#include "experiments/rod_experiment.h"

namespace phd::exp {
namespace {

struct Entry {
  const char* kind;
  Runner runner;
};

constexpr Entry kRunners[] = {
    {"rod", &run_rod_experiment},
    {"draco", &run_draco_experiment},
};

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

}  // namespace phd::exp
