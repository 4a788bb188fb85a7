// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// `celestim noise IN -c noise.json -o OUT [--seed N]`: applies a Noise JSON to one image or to
// every image of a folder. For each image NAME.ext it writes, atomically:
//   OUT/NAME.png          8/16-bit result (integer input, or a sensor's DN), or
//   OUT/NAME.tiff         float32 result (float input without a sensor)
//   OUT/NAME.noise.json   labels: run and image seeds, the options used (every field), the
//                         values drawn for random parameters (by their path in the Noise JSON),
//                         applied and skipped steps, dead pixels, rows and columns, radiation lines
//   OUT/NAME.histogram.png  before/after histograms (when asked)
// A single input may name its output file instead (OUT ending in .png, .tif or .tiff). The image
// seed is ImageSeed(run seed, file name), so an image gets the same noise alone or in a folder.
// The config is read and checked before any image; inputs are never overwritten.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace celestim {

struct NoiseRunOptions {
  std::string input;                  // an image file, or a folder (its images, not recursive)
  std::string config_file;            // Noise JSON (docs/noise.md)
  std::string output;                 // output folder, or output file for a single input
  std::optional<std::uint64_t> seed;  // run seed; default: the Noise JSON's "seed", else 0
  bool histograms = false;            // also write NAME.histogram.png
  int num_threads = 0;                // 0: every core (the output does not depend on it)
  bool progress = true;               // progress bar on standard error for several images
};

struct NoiseImageResult {
  std::string input;
  std::string output;
  std::string labels;
  std::string histogram;  // empty unless asked for
  std::uint64_t image_seed = 0;
  std::vector<std::string> applied_steps;
  std::vector<std::string> skipped_steps;
  std::vector<std::string> notes;  // what was adapted to the image (NoiseRecord::notes)
};

struct NoiseRunResult {
  std::uint64_t run_seed = 0;
  std::vector<NoiseImageResult> images;
};

// Throws InputError / ConfigError (bad config, unreadable or unsupported image, output clash).
NoiseRunResult RunNoiseOnPath(const NoiseRunOptions& options);

}  // namespace celestim
