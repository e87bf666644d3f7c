// SPDX-License-Identifier: BSD-3-Clause
// Which program made a result: phdlab's version (CMake's project(VERSION)) and the git commit it was built
// from. `phdlab --version` prints them; every summary.json records them under "program".
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace phd::exp {

// "0.1.0": project(phdlab VERSION ...) of the top-level CMakeLists.txt.
std::string program_version();
// The full commit hash of the source tree at build time, with "-dirty" when tracked files had changes, or
// "unknown" for a build outside git (a release tarball).
std::string program_commit();
// {"name": "phdlab", "version": ..., "commit": ...}: the "program" entry of summary.json.
nlohmann::json program_info();

}  // namespace phd::exp
