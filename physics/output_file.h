// SPDX-License-Identifier: BSD-3-Clause
// Output files written whole or not at all, and only ever as regular files.
//
//   const std::string tmp = partial_path("frame.png");   // "frame.png.partial-<pid>-<n>", beside it
//   ... write tmp ...
//   commit_partial(tmp, "frame.png");                     // re-checks the target, then renames
//
// A target that exists and is not a regular file (a folder, a device such as /dev/null, a FIFO, a
// socket, a symbolic link) is never replaced: check_output_target() refuses it with phd::InputError
// before anything is written, and commit_partial() checks again just before the rename.
#pragma once

#include <string>
#include <string_view>

namespace phd {

// A fresh temporary name beside `target`, unique to this process and call. Short enough for the
// file system whatever the target's name length (a name too long for a suffix gets a hashed one).
std::string partial_path(const std::string& target);

// Throws InputError("<what> <target>: ...") when target exists and is not a regular file, or when its
// folder does not exist or is not writable. `what` names the option or file kind, e.g. "--out".
void check_output_target(const std::string& target, const std::string& what);

// Renames partial onto target (after check_output_target); removes partial and throws InputError
// naming target (never the temporary name) on failure.
void commit_partial(const std::string& partial, const std::string& target, const std::string& what);

// Writes content to target through partial_path() and commit_partial().
void write_file_atomically(const std::string& target, std::string_view content, const std::string& what = "output");

// True when `name` (a file name, no folder) with `suffix_len` more bytes still fits the file system's
// name limit (255 bytes).
bool name_fits(const std::string& name, size_t suffix_len);

// A short stable hash of a text as 16 hexadecimal digits (FNV-1a 64).
std::string hex_hash(std::string_view text);

}  // namespace phd
