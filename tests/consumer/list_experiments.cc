// SPDX-License-Identifier: BSD-3-Clause
// The simulation side through find_package(phdlab COMPONENTS experiments): list the shipped experiments
// of the data folder given as argument (an installed <prefix>/share/phdlab).
#include <cstdio>
#include <cstdlib>

#include "experiments/build_info.h"
#include "experiments/experiment.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: list_experiments DATA_DIR\n");
    return 2;
  }
  setenv("PHDLAB_DATA_DIR", argv[1], 1);
  const auto experiments = phd::exp::list_experiments();
  std::printf("phdlab %s: %zu shipped experiments in %s\n", phd::exp::program_version().c_str(), experiments.size(),
              phd::exp::data_dir().c_str());
  return experiments.empty() ? 1 : 0;
}
