// SPDX-License-Identifier: BSD-3-Clause
// The message of the phd::InputError a call throws, or "" when it throws none (for tests that check
// what a reader says about bad input).
#pragma once

#include <functional>
#include <string>

#include "physics/errors.h"

namespace phd::exp {

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace phd::exp
