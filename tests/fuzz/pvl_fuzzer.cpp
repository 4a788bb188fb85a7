// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

// The PVL parser that reads ISIS3 and PDS3 labels.

#include "mission/pvl.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace celestim;
  return fuzz::ExpectOnlyInputErrors([&] { ParsePvl(fuzz::Text({data, size}), "fuzz.lbl"); });
}
