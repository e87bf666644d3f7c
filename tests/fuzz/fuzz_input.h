// SPDX-License-Identifier: BSD-3-Clause
// Fuzz inputs with several parts: the bytes are split at NUL characters (which no TOML, URDF or text
// mesh contains), the first part is the main text, the others are extra strings or files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace phd::fuzz {

// At most max_parts parts; the last one keeps any further NULs.
inline std::vector<std::string> split_parts(const std::uint8_t* data, std::size_t size, std::size_t max_parts) {
  std::vector<std::string> parts(1);
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0 && parts.size() < max_parts) {
      parts.emplace_back();
    } else {
      parts.back() += static_cast<char>(data[i]);
    }
  }
  return parts;
}

}  // namespace phd::fuzz
