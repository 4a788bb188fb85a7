// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Tests of components a machine may lack (a private network namespace for GigE Vision, a Slurm
// cluster) skip where they are missing, except where the README's test command says they must
// run: there CELESTIM_REQUIRE_<WHAT> is set and a skip becomes a failure, so CI cannot pass on a
// test that did not run.

#include <gtest/gtest.h>

#include <cstdlib>

namespace celestim::testing {

inline bool Required(const char* variable) { return std::getenv(variable) != nullptr; }

}  // namespace celestim::testing

// GTEST_SKIP() with `message`, or a failure when the environment variable `variable` is set.
#define CELESTIM_SKIP_UNLESS_REQUIRED(variable, message)              \
  do {                                                                \
    if (::celestim::testing::Required(variable)) {                    \
      FAIL() << variable << " is set, so this must run: " << message; \
    }                                                                 \
    GTEST_SKIP() << message;                                          \
  } while (false)
