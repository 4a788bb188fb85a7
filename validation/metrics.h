// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Image similarity metrics of the validation pipeline (CORTO paper, Section 3.1).
//
// Every metric works on single-channel images of any depth, converted to double in [0, 1]
// (8-bit / 255, 16-bit / 65535, float as it is): ToUnitRange.

#include <opencv2/core.hpp>

namespace celestim {

// CV_64FC1 copy of a single-channel image scaled to [0, 1] by its type's range.
cv::Mat ToUnitRange(const cv::Mat& image);

// NRMSE exactly as the paper's eq. 2: sqrt((1/d) Σ (t − f)²) / d, with d the number of pixels
// (the extra 1/d makes crops of different sizes comparable). Same-size images.
double Nrmse(const cv::Mat& template_image, const cv::Mat& real_image);

struct SsimOptions {
  int window_px = 11;     // Gaussian window size (odd)
  double sigma_px = 1.5;  // Gaussian window σ
  double k1 = 0.01, k2 = 0.03;
  double dynamic_range = 1;  // L of the [0, 1] images
  // false (skimage's structural_similarity with gaussian_weights): the mean over the windows
  // inside the image. true (MATLAB's ssim, which the CORTO paper used): the image is extended
  // by replicating its border and the map is averaged over every pixel.
  bool replicate_border = false;
  static SsimOptions Matlab() {
    SsimOptions options;
    options.replicate_border = true;
    return options;
  }
};

// Mean SSIM (Wang et al. 2004, eq. 3 with α = β = γ = 1, C3 = C2/2) over the windows that lie
// entirely inside the image (or, with replicate_border, over every pixel). SSIM(x, x) is
// exactly 1 and SSIM(x, y) = SSIM(y, x) bit for bit.
double Ssim(const cv::Mat& a, const cv::Mat& b, const SsimOptions& options = {});

// Standard deviation of additive white noise in an image (its own units), robust to structure:
// the image is filtered with Immerkær's kernel [1 −2 1; −2 4 −2; 1 −2 1] (second differences,
// blind to constants and linear ramps; white noise of σ comes out with σ·6) and σ is the median
// absolute response, 1.4826 · median / 6, so that edges and craters (few pixels) do not count.
// Neighbourhoods touching a pixel at 0 or at full scale are left out (clipped noise is not
// Gaussian). Returns 0 for images smaller than 3×3 or without an unclipped neighbourhood.
double EstimateNoiseSigma(const cv::Mat& image);

// Best match of a template in an image by normalised cross-correlation (eq. 1).
struct NccMatch {
  double peak = 0;   // γ at the best offset, in [−1, 1]
  int offset_x = 0;  // integer top-left corner of the template in the image
  int offset_y = 0;
  double subpixel_x = 0;  // refined offset: a parabola through the peak and its neighbours
  double subpixel_y = 0;
};

// Slides `templ` over `image` (templ no larger than image). Throws InputError otherwise or
// when the template is constant (γ undefined).
NccMatch MatchNcc(const cv::Mat& image, const cv::Mat& templ);

}  // namespace celestim
