// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The noise block as a chain: the enabled steps run in the paper's order, each on the previous
// step's output (CORTO's Python port applies step 3 to the original image, which drops both
// blurs; celestim does not):
//   1 gaussian_blur, 2 motion_blur, [sensor], 3 generic_noise, 4 gamma, brightness,
//   5 dead_pixels, 6 dead_buckets, 7 blooming, 8 radiation_lines.
// A step whose strength is zero (noise/noise_steps.h: IsIdentity) is skipped, not run.
//
// With a sensor, the input is a float image of electrons (or photons): the two blurs act on it
// as the optics would, the EMVA 1288 model (noise/sensor_model.h) turns it into DN of the
// sensor's bit depth, and the later steps work on those DN with intensity 1 = 2^bits − 1.
// Without one, the input is any noise image type (noise/noise_steps.h) and the output has its type.

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "noise/noise_steps.h"
#include "noise/sensor_model.h"

namespace celestim {

// Why cosmic_rays is refused without a sensor (for the Noise JSON reader's message too).
inline constexpr const char* kCosmicRaysNeedASensor =
    "needs a \"sensor\" block: the hits are charge, counted in electrons before the sensor reads "
    "them out";
inline constexpr const char* kPixelDefectsNeedASensor =
    "needs a \"sensor\" block: dead and hot pixels act on the charge before the sensor reads it "
    "out";

// Every step is off unless set.
struct NoiseOptions {
  std::optional<GaussianBlurOptions> gaussian_blur;
  std::optional<MotionBlurOptions> motion_blur;
  std::optional<EmvaSensorOptions> sensor;
  std::optional<GenericNoiseOptions> generic_noise;
  std::optional<GammaOptions> gamma;
  std::optional<BrightnessOptions> brightness;
  std::optional<DeadPixelsOptions> dead_pixels;
  std::optional<DeadBucketsOptions> dead_buckets;
  std::optional<BloomingOptions> blooming;
  std::optional<RadiationOptions> radiation_lines;
  std::optional<PixelDefectOptions> pixel_defects;  // on electrons, before the sensor (needs one)
  std::optional<CosmicRayOptions> cosmic_rays;      // on electrons, before the sensor (needs one)
  void Check() const;                               // each set step's Check()
};

// What a run did, for the image's labels.
struct NoiseRecord {
  std::vector<std::string> applied;  // steps run, in order (JSON block names)
  std::vector<std::string> skipped;  // steps set but of zero strength
  std::vector<cv::Point> dead_pixels;
  // What was adapted to the image, for a warning (e.g. CORTO's 2048² dead-pixel frame scaled).
  std::vector<std::string> notes;
  std::vector<int> dead_rows;
  std::vector<int> dead_columns;
  int blooming_pixels = 0;
  std::vector<RadiationLine> radiation_lines;
  std::vector<CosmicRayHit> cosmic_rays;
  PixelDefectCounts pixel_defects;
};

struct NoiseOutput {
  cv::Mat image;
  NoiseRecord record;
  double full_scale = 1;  // value of intensity 1 in `image` (2^bits − 1 after a sensor)
};

// Throws InputError for an unsupported image (a sensor needs CV_32FC1) or options that do not
// fit it (pixels outside, more dead lines than the image has).
NoiseOutput ApplyNoise(const cv::Mat& image, const NoiseOptions& options, std::uint64_t seed);

}  // namespace celestim
