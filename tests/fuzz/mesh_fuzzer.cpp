// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

// The shape-model readers: OBJ, PLY (ASCII and binary) and ICQ, chosen by the first byte.

#include "core/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace celestim;
  const fuzz::Choice choice = fuzz::Choose(data, size, 3);
  static constexpr const char* kExtensions[] = {".obj", ".ply", ".icq"};
  const std::string path = fuzz::WriteScratchFile(choice.rest, kExtensions[choice.which]);
  return fuzz::ExpectOnlyInputErrors([&] { LoadMesh(path); });
}
