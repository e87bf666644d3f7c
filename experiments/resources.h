// SPDX-License-Identifier: BSD-3-Clause
// Bounded resources: how many cases a run may have, and whether its memory fits the machine.
//
// A run is refused up front (InputError, exit 2) rather than dying half-way of bad_alloc or the OOM
// killer: each runner estimates its peak memory from the step count, the number of cases and how many
// of them run at once, and compares it with MemAvailable of /proc/meminfo.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace phd::exp {

class Config;

// The most cases (controllers x masses or payloads) one experiment file may define.
constexpr std::size_t kMaxCases = 256;

// config.fail(key, ...) when `cases` (= a x b, given to name them) exceeds kMaxCases.
void check_case_count(const Config& config, const std::string& key, std::size_t a, const std::string& a_key,
                      std::size_t b, const std::string& b_key);

// MemAvailable of /proc/meminfo [bytes]; 0 when it cannot be read (then no run is refused for memory).
std::uint64_t available_memory_bytes();

// "19 GB", "850 MB": a byte count for a message, two significant figures.
std::string format_bytes(std::uint64_t bytes);

// Throws InputError when needed_bytes exceeds available_bytes (when that is known), e.g.
// "rod_chirp.toml: needs about 19 GB for 4 cases x 36000 s, this machine has 12 GB available: <advice>".
void check_memory(const std::string& source, std::uint64_t needed_bytes, std::uint64_t available_bytes,
                  std::size_t cases, double duration_s, const std::string& advice);

}  // namespace phd::exp
