// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Internal to noise/: the float working copy that the steps of noise/noise_steps.h operate on,
// so that a chain of steps converts the image once, and the step bodies the pipeline calls.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "noise/noise_steps.h"

namespace celestim {

// Keys of the counter-based streams: SampleStream(seed, tag, row or item index).
enum NoiseStreamTag : std::uint64_t {
  kGenericNoiseStream = 0x6e6f697365000001,
  kDeadPixelStream,
  kDeadRowStream,
  kDeadColumnStream,
  kBucketKindStream,
  kRadiationStream,
  kSensorFrameStream,
  kPrnuStream,
  kDsnuStream,
  kParameterStream,
  kCosmicRayStream,
};

struct WorkingImage {
  cv::Mat values;         // CV_32FC1 in the image's own units (DN for integer images)
  int type = CV_32FC1;    // the type of the image it stands for
  double full_scale = 1;  // the value of intensity 1 (2^bits − 1, or 1 for float images)
  bool IsInteger() const { return type != CV_32FC1; }
};

// A float copy of a CV_8UC1/CV_16UC1/CV_32FC1 image, full scale from its type.
WorkingImage ToWorking(const cv::Mat& image);
// Back to `type`: integer values are already integral (QuantizeInPlace), so this only converts.
cv::Mat FromWorking(const WorkingImage& image);
// For integer types, rounds half away from zero and saturates to [0, full_scale] (MATLAB's
// im2uint8 / im2uint16); float images are left as they are.
void QuantizeInPlace(WorkingImage& image);
// Rounds half away from zero (floor(v + ½) for v ≥ −½) and saturates to [0, full_scale]. Inline:
// the sensor model calls it once a pixel.
inline float RoundAndSaturate(double value, double full_scale) {
  // Truncating v + ½ equals rounding half away from zero for v ≥ −½; smaller values saturate.
  const double clamped = std::clamp(value, 0.0, full_scale);
  return static_cast<float>(static_cast<std::int64_t>(clamped + 0.5));
}

// Runs body(begin_row, end_row) over [0, rows) in parallel chunks. A body that keys its random
// streams by row gives the same result on any number of threads.
void ParallelRows(int rows, const std::function<void(int, int)>& body);

// Step bodies, in place; semantics in noise/noise_steps.h. Each quantises its result.
void GaussianBlurInPlace(WorkingImage& image, const GaussianBlurOptions& options);
void MotionBlurInPlace(WorkingImage& image, const MotionBlurOptions& options);
void GenericNoiseInPlace(WorkingImage& image,
                         const GenericNoiseOptions& options,
                         std::uint64_t seed);
void GammaInPlace(WorkingImage& image, const GammaOptions& options);
void BrightnessInPlace(WorkingImage& image, const BrightnessOptions& options);
std::vector<cv::Point> DeadPixelsInPlace(WorkingImage& image,
                                         const DeadPixelsOptions& options,
                                         std::uint64_t seed);
struct DeadLines {
  std::vector<int> rows;
  std::vector<int> columns;
};
DeadLines DeadBucketsInPlace(WorkingImage& image,
                             const DeadBucketsOptions& options,
                             std::uint64_t seed);
int BloomingInPlace(WorkingImage& image, const BloomingOptions& options);
std::vector<RadiationLine> RadiationLinesInPlace(WorkingImage& image,
                                                 const RadiationOptions& options,
                                                 std::uint64_t seed);
// On electrons (not quantised: the sensor follows). Throws InputError for a map of another size.
PixelDefectCounts PixelDefectsInPlace(WorkingImage& image,
                                      const PixelDefectOptions& options,
                                      double exposure_s);
std::vector<CosmicRayHit> CosmicRaysInPlace(WorkingImage& image,
                                            const CosmicRayOptions& options,
                                            double exposure_s,
                                            std::uint64_t seed);

}  // namespace celestim
