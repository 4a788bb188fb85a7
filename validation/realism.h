// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Statistics of how real a synthetic frame looks that do not depend on where each boulder is:
// a surface with the right roughness, shadows and brightness distribution scores well even when
// its rocks are not the real rocks (which no shape model holds). Used by `celestim mission
// reproduce` (summary.json "realism") and the realism bench, beside SSIM and the NCC peak.
//
// Images are single channel, any depth, compared on [0, 1] (validation/metrics.h ToUnitRange);
// real and synthetic must have the same size (the aligned crops of the validation pipeline).

#include <opencv2/core.hpp>
#include <vector>

namespace celestim {

// Slope β of the radially averaged power spectrum P(f) ∝ f^β of the image (mean removed, 2-D
// Hann window), fitted by least squares to log P over log f in 24 logarithmic bins between
// f = 4 / (smaller side) and 0.25 cycles per pixel (above that, pixel noise and aliasing rule).
// A fractal surface with height spectrum f^−β shows a slope near β; a smooth render is steeper
// (more negative) than a rough real frame. Throws InputError for images under 32 × 32 px.
double PowerSpectrumSlope(const cv::Mat& image);

// Fraction of pixels darker than `threshold` × the image's 99th percentile (its own bright
// level, so that an exposure difference does not count): the shadowed share of the frame.
double ShadowFraction(const cv::Mat& image, double threshold = 0.1);

// Wasserstein-1 (earth mover's) distance between two samples' distributions: the mean absolute
// difference of their quantile functions, in the samples' unit; 0 for equal distributions and
// exactly c for a sample and its copy shifted by c.
double WassersteinDistance(std::vector<double> a, std::vector<double> b);

// Gradient magnitudes (Sobel, 3 × 3, / 8: unit-range change per pixel) of the image.
std::vector<double> GradientMagnitudes(const cv::Mat& image);

struct RealismComparison {
  double ssim = 0;         // skimage convention (validation/metrics.h Ssim)
  double ssim_matlab = 0;  // MATLAB's ssim: replicate padding, mean over the full map
  double psd_slope_real = 0, psd_slope_synthetic = 0;
  // |β_synthetic − β_real| / |β_real|. The three slopes are NaN for crops under 32 × 32 px.
  double psd_slope_relative_error = 0;
  // W1 of the gradient magnitudes over the real frame's mean gradient magnitude.
  double gradient_distance = 0;
  double shadow_fraction_real = 0, shadow_fraction_synthetic = 0;
  double brightness_distance = 0;  // W1 of the unit-range brightness
};

RealismComparison CompareRealism(const cv::Mat& real, const cv::Mat& synthetic);

}  // namespace celestim
