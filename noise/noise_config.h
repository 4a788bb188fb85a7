// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The Noise JSON (docs/noise.md): one block per step with celestim's field names, or CORTO's flat
// parameter dictionary (shared/reference/corto-formats.md §7: sigma_blur, motion_length, …),
// converted to the same blocks. Any value may be a distribution (noise/parameter_sampling.h),
// drawn per image in the units and at the path written in the file. Every key is checked, errors
// name the file, the JSON Pointer of the field as written in that file and the value, and every
// distribution is tried at its bounds on loading, so a bad range fails before any image is
// processed.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "noise/noise_pipeline.h"
#include "noise/parameter_sampling.h"

namespace celestim {

struct NoiseConfig {
  std::string source_file;
  bool corto_form = false;  // CORTO's parameter names, converted to blocks after each draw
  nlohmann::json document;  // as written; values may be distribution objects
  std::vector<RandomParameter> random_parameters;  // paths as written
  std::optional<std::uint64_t> seed;               // "seed": run seed when none is given
};

// Reads, converts and checks a Noise JSON. Throws InputError / ConfigError.
NoiseConfig LoadNoiseConfig(const std::string& path);
NoiseConfig ReadNoiseConfig(const nlohmann::json& json, const std::string& source_name);

// The options of a document in block form without distributions. Throws ConfigError.
NoiseOptions ReadNoiseOptions(const JsonReader& root);
// Block form with every field of every set step (ReadNoiseOptions reads it back unchanged).
nlohmann::json NoiseOptionsToJson(const NoiseOptions& options);

struct SampledNoiseOptions {
  NoiseOptions options;
  std::vector<SampledParameter> sampled;  // paths as written in the source file
};
// Draws every random parameter for one image. Throws ConfigError if a cross-field rule fails for
// the drawn values (e.g. a drawn minimum above a drawn maximum), naming the image seed.
SampledNoiseOptions SampleNoiseOptions(const NoiseConfig& config, std::uint64_t image_seed);

// Per-image seed from the run seed and the image's file name: an image gets the same noise
// whether it is processed alone or in a folder, and whatever the other files are.
std::uint64_t ImageSeed(std::uint64_t run_seed, const std::string& image_name);

// What a run did (applied/skipped steps, dead pixels and lines, radiation lines), for labels.
nlohmann::json NoiseRecordToJson(const NoiseRecord& record);

}  // namespace celestim
