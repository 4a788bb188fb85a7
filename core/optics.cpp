// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/optics.h"

#include <cmath>

#include "core/errors.h"
#include "core/image_io.h"

namespace celestim {

cv::Mat LoadPsfImage(const std::string& path, int oversampling) {
  if (oversampling < 1 || oversampling > 64) {
    throw InputError(path + ": PSF oversampling " + std::to_string(oversampling) +
                     " is not in 1..64");
  }
  const cv::Mat raw = ReadImage(path);
  if (raw.channels() != 1) {
    throw InputError(path + ": a PSF image must have one channel (it has " +
                     std::to_string(raw.channels()) + ")");
  }
  const auto odd_pixels = [&](int samples) {
    return samples % oversampling == 0 && (samples / oversampling) % 2 == 1;
  };
  if (!odd_pixels(raw.cols) || !odd_pixels(raw.rows)) {
    throw InputError(path + ": a PSF image of " + std::to_string(raw.cols) + " × " +
                     std::to_string(raw.rows) + " samples at oversampling " +
                     std::to_string(oversampling) +
                     " is not an odd number of image pixels on each axis (expected " +
                     std::to_string(oversampling) + " × (2k + 1) samples, centred on the file)");
  }
  cv::Mat samples;
  raw.convertTo(samples, CV_64F);
  double min_value = 0, max_value = 0;
  cv::minMaxLoc(samples, &min_value, &max_value);
  if (!std::isfinite(min_value) || !std::isfinite(max_value) || cv::checkRange(samples) == false) {
    throw InputError(path + ": the PSF image holds NaN or infinite values");
  }
  if (min_value < 0) {
    throw InputError(path + ": the PSF image has negative values (smallest " +
                     std::to_string(min_value) +
                     "); subtract the background and clip at 0 before using it");
  }
  const int width = raw.cols / oversampling, height = raw.rows / oversampling;
  cv::Mat kernel(height, width, CV_64F);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const cv::Rect block(x * oversampling, y * oversampling, oversampling, oversampling);
      kernel.at<double>(y, x) = cv::sum(samples(block))[0];
    }
  }
  const double total = cv::sum(kernel)[0];
  if (!(total > 0)) throw InputError(path + ": the PSF image is all zero");
  return kernel / total;
}

}  // namespace celestim
