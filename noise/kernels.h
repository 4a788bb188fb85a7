// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Filter kernels of MATLAB's imgaussfilt and fspecial('motion'), as CV_64FC1 matrices
// (shared/reference/matlab-noise.md). Kernel rows run down the image, columns to the right.

#include <opencv2/core.hpp>

namespace celestim {

// imgaussfilt's default filter size along one axis: 2·ceil(2σ) + 1 (σ = 0 gives 1).
int DefaultGaussianFilterSize(double sigma_px);

// 1×size row of exp(−x²/(2σ²)) at x = −(size − 1)/2 … (size − 1)/2, normalised to sum 1.
// σ = 0 gives a unit impulse. `size` must be odd and ≥ 1.
cv::Mat GaussianKernel1D(double sigma_px, int size);

// MATLAB's 2-D Gaussian (images.internal.createGaussianKernel): rows×cols samples of
// exp(−(x²/σ_h² + y²/σ_v²)/2), entries below eps·max set to 0, normalised to sum 1. It equals
// the outer product of the two 1-D kernels except for those sub-eps entries, so blurring runs
// separably. A zero σ makes that axis an impulse. Sizes must be odd.
cv::Mat GaussianKernel2D(double sigma_vertical_px, double sigma_horizontal_px, int rows, int cols);

// fspecial('motion', len, theta): weights max(0, 1 − d), d the distance from each pixel to a
// segment of length len through the centre at theta degrees counter-clockwise from +x (towards
// the top-right, rows growing downwards), with MATLAB's end-point rule and size rule, normalised to
// sum 1; point-symmetric, odd rows × odd columns. len < 1 is taken as 1 (a 1×1 identity).
// Trigonometry is exact at multiples of 90°, so θ = 0 and θ = 90 give exactly 1/len entries
// (odd len) where MATLAB's cos(π/2) = 6e-17 leaves 1e-16 deviations; MATLAB's eps guards in the
// weights and in the normalisation (below 1e-15 relative) are left out.
cv::Mat MotionKernel(double length_px, double angle_deg);

}  // namespace celestim
