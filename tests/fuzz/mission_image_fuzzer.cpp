// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

// Flown-mission frames: ISIS3 cubes (label, tables, pixels), PDS3 and PDS4 labels with their
// image, and FITS, chosen by the first byte; then what `mission import` asks of the frame.

#include "mission/mission_image.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace celestim;
  const fuzz::Choice choice = fuzz::Choose(data, size, 4);
  static constexpr const char* kExtensions[] = {".cub", ".img", ".xml", ".fits"};
  const std::string path = fuzz::WriteScratchFile(choice.rest, kExtensions[choice.which]);
  return fuzz::ExpectOnlyInputErrors([&] {
    const MissionImage image = ReadMissionImage(path);
    MissingGeometry(image);
    UnitImage(image);
  });
}
