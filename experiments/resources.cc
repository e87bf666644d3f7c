// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/resources.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "experiments/config.h"
#include "physics/errors.h"

namespace phd::exp {

void check_case_count(const Config& config, const std::string& key, std::size_t a, const std::string& a_key,
                      std::size_t b, const std::string& b_key) {
  // a * b without overflow: b <= kMaxCases / a.
  if (a == 0 || b == 0 || b <= kMaxCases / a) return;
  config.fail(key, "at most " + std::to_string(kMaxCases) + " cases (" + a_key + " x " + b_key + " = " +
                       std::to_string(a) + " x " + std::to_string(b) + ")");
}

std::uint64_t available_memory_bytes() {
  std::ifstream f("/proc/meminfo");
  std::string line;
  while (std::getline(f, line)) {
    std::istringstream s(line);
    std::string name, unit;
    std::uint64_t kb = 0;
    if (s >> name >> kb >> unit && name == "MemAvailable:") return kb * 1024;
  }
  return 0;
}

std::string format_bytes(std::uint64_t bytes) {
  const double mb = static_cast<double>(bytes) / (1024.0 * 1024.0);
  char buf[32];
  if (mb >= 1024.0) {
    const double gb = mb / 1024.0;
    std::snprintf(buf, sizeof buf, gb >= 10.0 ? "%.0f GB" : "%.1f GB", gb);
  } else {
    std::snprintf(buf, sizeof buf, mb >= 10.0 ? "%.0f MB" : "%.1f MB", mb);
  }
  return buf;
}

void check_memory(const std::string& source, std::uint64_t needed, std::uint64_t available, std::size_t cases,
                  double duration_s, const std::string& advice) {
  if (available == 0 || needed <= available) return;
  char dur[32];
  std::snprintf(dur, sizeof dur, "%g", duration_s);
  throw InputError(source + ": needs about " + format_bytes(needed) + " of memory for " + std::to_string(cases) +
                   (cases == 1 ? " case" : " cases") + " x " + dur + " s, this machine has " + format_bytes(available) +
                   " available: " + advice);
}

}  // namespace phd::exp
