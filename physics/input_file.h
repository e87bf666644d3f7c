// SPDX-License-Identifier: BSD-3-Clause
// Reading user-named input files safely: only regular files, and only up to a size cap.
//
// A path naming a FIFO, a device (/dev/zero), a socket or a folder is refused before it is opened (a FIFO
// would block the open, /dev/zero would read until memory runs out); so is a file larger than the cap.
// Errors are phd::InputError "<path>: <what> is not a regular file (a FIFO)" or
// "<path>: <what> is 20 MiB, more than the 16 MiB accepted".
#pragma once

#include <cstdint>
#include <string>

namespace phd::physics {

constexpr std::uintmax_t kMiB = 1024 * 1024;
constexpr std::uintmax_t kMaxExperimentFileBytes = 1 * kMiB;
constexpr std::uintmax_t kMaxUrdfFileBytes = 16 * kMiB;
constexpr std::uintmax_t kMaxMeshFileBytes = 64 * kMiB;
constexpr std::uintmax_t kMaxFontFileBytes = 64 * kMiB;

// Throws InputError unless path is (or links to) a regular file of at most max_bytes. what: "URDF file".
void check_regular_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what);

// check_regular_file, then the whole content. The file is opened without blocking and checked again
// through its descriptor, so a path swapped for a FIFO in between is refused too.
std::string read_regular_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what);

}  // namespace phd::physics
