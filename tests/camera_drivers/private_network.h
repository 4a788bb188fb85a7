// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// The network the GigE Vision tests run in: a private network namespace holding only the
// loopback interface, entered once before any test starts (unshare(CLONE_NEWNET), as root), so
// that nothing a test does can reach another host and fakes get 127.0.0.x addresses of their
// own. Without the privilege the GigE Vision tests skip with the reason (fail when
// CELESTIM_REQUIRE_GIGE is set).
#include <string>

#include "tests/support/require.h"

namespace celestim::testing {

// "" when this process runs in its private namespace, otherwise why it does not.
const std::string& PrivateNetworkProblem();

// Adds `ipv4` (127.x.y.z) to the private loopback interface; "" or the reason it failed.
std::string AddLoopbackAddress(const std::string& ipv4);

}  // namespace celestim::testing

// Skips the current test unless the private network is up and `address` is on it.
#define CELESTIM_REQUIRE_LOOPBACK_ADDRESS(address)                                                 \
  do {                                                                                             \
    if (!::celestim::testing::PrivateNetworkProblem().empty()) {                                   \
      CELESTIM_SKIP_UNLESS_REQUIRED("CELESTIM_REQUIRE_GIGE",                                       \
                                    "GigE Vision tests need a private network namespace: "         \
                                        << ::celestim::testing::PrivateNetworkProblem());          \
    }                                                                                              \
    const std::string celestim_address_problem = ::celestim::testing::AddLoopbackAddress(address); \
    ASSERT_TRUE(celestim_address_problem.empty()) << celestim_address_problem;                     \
  } while (false)
