// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The message of the InputError a call throws, for tests that check what an error names.

#include <functional>
#include <string>

#include "core/errors.h"

namespace celestim::testing {

// The what() of the InputError (ConfigError included) that `call` throws; "" when it throws none.
inline std::string InputErrorMessage(const std::function<void()>& call) {
  try {
    call();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace celestim::testing
