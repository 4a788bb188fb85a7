// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/kernels.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace celestim {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Unnormalised Gaussian sample; a zero σ is an impulse at the centre.
double GaussianWeight(double offset, double sigma) {
  if (sigma == 0) return offset == 0 ? 1.0 : 0.0;
  return std::exp(-offset * offset / (2 * sigma * sigma));
}

void NormaliseToUnitSum(cv::Mat& kernel) { kernel /= cv::sum(kernel)[0]; }

// cos and sin of an angle in degrees in [0, 180), exact at 0 and 90.
void CosSinDegrees(double angle_deg, double* cos_value, double* sin_value) {
  if (angle_deg == 0) {
    *cos_value = 1;
    *sin_value = 0;
  } else if (angle_deg == 90) {
    *cos_value = 0;
    *sin_value = 1;
  } else {
    const double phi = angle_deg / 180 * std::numbers::pi;
    *cos_value = std::cos(phi);
    *sin_value = std::sin(phi);
  }
}

}  // namespace

int DefaultGaussianFilterSize(double sigma_px) {
  return 2 * static_cast<int>(std::ceil(2 * sigma_px)) + 1;
}

cv::Mat GaussianKernel1D(double sigma_px, int size) {
  CV_Assert(size >= 1 && size % 2 == 1 && sigma_px >= 0);
  cv::Mat kernel(1, size, CV_64FC1);
  const int radius = size / 2;
  for (int i = 0; i < size; ++i) kernel.at<double>(i) = GaussianWeight(i - radius, sigma_px);
  NormaliseToUnitSum(kernel);
  return kernel;
}

cv::Mat GaussianKernel2D(double sigma_vertical_px, double sigma_horizontal_px, int rows, int cols) {
  CV_Assert(rows >= 1 && rows % 2 == 1 && cols >= 1 && cols % 2 == 1);
  CV_Assert(sigma_vertical_px >= 0 && sigma_horizontal_px >= 0);
  cv::Mat kernel(rows, cols, CV_64FC1);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      kernel.at<double>(r, c) = GaussianWeight(r - rows / 2, sigma_vertical_px) *
                                GaussianWeight(c - cols / 2, sigma_horizontal_px);
    }
  }
  double max_value = 0;
  cv::minMaxLoc(kernel, nullptr, &max_value);
  kernel.setTo(0, kernel < kEps * max_value);
  NormaliseToUnitSum(kernel);
  return kernel;
}

cv::Mat MotionKernel(double length_px, double angle_deg) {
  const double len = std::max(1.0, length_px);
  const double half = (len - 1) / 2;
  double phi_deg = std::fmod(angle_deg, 180.0);
  if (phi_deg < 0) phi_deg += 180;
  double cos_phi = 0;
  double sin_phi = 0;
  CosSinDegrees(phi_deg, &cos_phi, &sin_phi);
  // MATLAB's sign(cos φ); at 90° its cos(π/2) is +6e-17, so the x axis runs positive there.
  const int x_sign = cos_phi < 0 ? -1 : 1;
  constexpr double kLineWidth = 1;
  // The half kernel spans x = 0, ±1 … sx and y = 0 … sy; the eps term keeps 0° and 90° exact.
  const int sx = static_cast<int>(std::trunc(half * cos_phi + kLineWidth * x_sign - len * kEps));
  const int sy = static_cast<int>(std::trunc(half * sin_phi + kLineWidth - len * kEps));
  const int half_cols = std::abs(sx);
  cv::Mat kernel = cv::Mat::zeros(2 * sy + 1, 2 * half_cols + 1, CV_64FC1);
  for (int y = 0; y <= sy; ++y) {
    for (int i = 0; i <= half_cols; ++i) {
      const int x = i * x_sign;
      const double across = y * cos_phi - x * sin_phi;  // signed distance to the line
      double distance = std::abs(across);
      // Pixels at or beyond the end point's radius, within the line width: distance to the end
      // point, |t| being the coordinate along the line (MATLAB writes t as (x + d·sin φ)/cos φ).
      if (std::sqrt(double(x * x + y * y)) >= half && distance <= kLineWidth) {
        const double along = x * cos_phi + y * sin_phi;
        const double to_end = half - std::abs(along);
        distance = std::sqrt(across * across + to_end * to_end);
      }
      const double weight = std::max(0.0, kLineWidth - distance);
      // Geometric (x, y) with y up lands at row centre − y, column centre + x, and its mirror
      // image (−x, −y) makes the kernel point-symmetric.
      kernel.at<double>(sy - y, half_cols + x) = weight;
      kernel.at<double>(sy + y, half_cols - x) = weight;
    }
  }
  NormaliseToUnitSum(kernel);
  return kernel;
}

}  // namespace celestim
