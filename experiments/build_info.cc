// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/build_info.h"

#include "phdlab_build_info.h"  // generated into the build tree at every build (cmake/write_build_info.cmake)

namespace phd::exp {

std::string program_version() { return PHDLAB_VERSION; }

std::string program_commit() { return PHDLAB_GIT_COMMIT; }

nlohmann::json program_info() {
  return {{"name", "phdlab"}, {"version", program_version()}, {"commit", program_commit()}};
}

}  // namespace phd::exp
