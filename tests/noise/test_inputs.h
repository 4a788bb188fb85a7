// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Inputs of the noise tests and of the noise benchmark: an image like a rendered body, and
// options that switch every step of the chain on.

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "noise/noise_pipeline.h"

namespace celestim::testing {

// Intensities of a lit disk of a third of the side in radius on a faint (0.02) background:
// core_gain · (1 − d²) at a distance d in radii, clipped at 1, so that a gain above 1 saturates
// the core. CV_32FC1, side × side.
inline cv::Mat BodyIntensity(int side, double core_gain) {
  cv::Mat image(side, side, CV_32FC1);
  for (int r = 0; r < side; ++r) {
    for (int c = 0; c < side; ++c) {
      const double d = std::hypot(c - side / 2.0, r - side / 2.0) / (side / 3.0);
      image.at<float>(r, c) =
          static_cast<float>(d < 1 ? std::min(1.0, core_gain * (1 - d * d)) : 0.02);
    }
  }
  return image;
}

// Every step of the paper's chain on (plus the brightness gain), with the strengths the tests
// and the benchmark share; dead buckets and blooming keep their defaults for the caller to set.
inline NoiseOptions EveryNoiseStep(double blur_sigma_px,
                                   double motion_length_px,
                                   int dead_pixels,
                                   int radiation_lines) {
  NoiseOptions o;
  o.gaussian_blur = GaussianBlurOptions{};
  o.gaussian_blur->sigma_vertical_px = o.gaussian_blur->sigma_horizontal_px = blur_sigma_px;
  o.motion_blur = MotionBlurOptions{};
  o.motion_blur->length_px = motion_length_px;
  o.motion_blur->angle_deg = 30;
  o.generic_noise = GenericNoiseOptions{};
  o.generic_noise->mean = 0.01;
  o.generic_noise->variance = 1e-4;
  o.gamma = GammaOptions{};
  o.gamma->gamma = 1.2;
  o.brightness = BrightnessOptions{};
  o.brightness->gain = 1.17;
  o.dead_pixels = DeadPixelsOptions{};
  o.dead_pixels->count = dead_pixels;
  o.dead_buckets = DeadBucketsOptions{};
  o.blooming = BloomingOptions{};
  o.radiation_lines = RadiationOptions{};
  o.radiation_lines->count = radiation_lines;
  return o;
}

}  // namespace celestim::testing
