// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

// The JSON readers: scene, geometry and body files in celestim's own format and in CORTO's, and
// the pose and intrinsics records of calibration and HIL files. The input is one JSON text; the
// first byte picks the reader.

#include "core/config_io.h"
#include "core/corto_import.h"
#include "core/json_reader.h"
#include "core/record_json.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace celestim;
  const fuzz::Choice choice = fuzz::Choose(data, size, 7);
  return fuzz::ExpectOnlyInputErrors([&] {
    const std::string file = "fuzz.json";
    const nlohmann::json json = ParseJsonText(fuzz::Text(choice.rest), file);
    switch (choice.which) {
      case 0:
        ReadScene(json, file);
        break;
      case 1:
        ReadGeometry(json, file);
        break;
      case 2:
        ReadBody(json, file);
        break;
      case 3:
        ImportCortoScene(json, file);
        break;
      case 4:
        ImportCortoGeometry(json, file, 1000.0);
        break;
      case 5:
        ReadPoseJson(JsonReader(json, file));
        break;
      default:
        ReadCameraIntrinsicsJson(JsonReader(json, file));
        break;
    }
  });
}
