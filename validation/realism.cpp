// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "validation/realism.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/errors.h"
#include "validation/metrics.h"

namespace celestim {
namespace {

std::vector<double> Values(const cv::Mat& unit) {
  std::vector<double> values;
  values.reserve(unit.total());
  for (int y = 0; y < unit.rows; ++y) {
    const double* row = unit.ptr<double>(y);
    values.insert(values.end(), row, row + unit.cols);
  }
  return values;
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  const auto k =
      static_cast<std::ptrdiff_t>(std::round(q * static_cast<double>(values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[static_cast<std::size_t>(k)];
}

cv::Mat HannWindow(cv::Size size) {
  cv::Mat window;
  cv::createHanningWindow(window, size, CV_64F);
  return window;
}

}  // namespace

double PowerSpectrumSlope(const cv::Mat& image) {
  if (image.rows < 32 || image.cols < 32) {
    throw InputError("power-spectrum slope: the image (" + std::to_string(image.cols) + " × " +
                     std::to_string(image.rows) + " px) is smaller than 32 × 32 px");
  }
  cv::Mat unit = ToUnitRange(image);
  double lo = 0, hi = 0;
  cv::minMaxLoc(unit, &lo, &hi);
  if (!(hi > lo)) return 0;  // a constant image has no spectrum to fit
  unit -= cv::mean(unit)[0];
  const cv::Mat windowed = unit.mul(HannWindow(unit.size()));
  cv::Mat spectrum;
  cv::dft(windowed, spectrum, cv::DFT_COMPLEX_OUTPUT);
  const int n = std::min(unit.rows, unit.cols);
  const double f_lo = 4.0 / n, f_hi = 0.25;
  constexpr int kBins = 24;
  std::vector<double> power_sum(kBins, 0.0);
  std::vector<int> count(kBins, 0);
  const double log_lo = std::log(f_lo), log_span = std::log(f_hi) - log_lo;
  for (int y = 0; y < spectrum.rows; ++y) {
    // DFT index → signed frequency in cycles per pixel.
    const double fy = (y <= spectrum.rows / 2 ? y : y - spectrum.rows) / double(spectrum.rows);
    const cv::Vec2d* row = spectrum.ptr<cv::Vec2d>(y);
    for (int x = 0; x < spectrum.cols; ++x) {
      const double fx = (x <= spectrum.cols / 2 ? x : x - spectrum.cols) / double(spectrum.cols);
      const double f = std::hypot(fx, fy);
      if (f < f_lo || f >= f_hi) continue;
      const int bin =
          std::min(kBins - 1, static_cast<int>((std::log(f) - log_lo) / log_span * kBins));
      power_sum[static_cast<std::size_t>(bin)] += row[x][0] * row[x][0] + row[x][1] * row[x][1];
      ++count[static_cast<std::size_t>(bin)];
    }
  }
  // Least squares of log P on log f, one point per non-empty bin (its centre).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int points = 0;
  for (int b = 0; b < kBins; ++b) {
    const auto i = static_cast<std::size_t>(b);
    if (count[i] == 0 || !(power_sum[i] > 0)) continue;
    const double log_f = log_lo + (b + 0.5) / kBins * log_span;
    const double log_p = std::log(power_sum[i] / count[i]);
    sx += log_f;
    sy += log_p;
    sxx += log_f * log_f;
    sxy += log_f * log_p;
    ++points;
  }
  if (points < 3) return 0;  // a constant image: no spectrum to fit
  return (points * sxy - sx * sy) / (points * sxx - sx * sx);
}

double ShadowFraction(const cv::Mat& image, double threshold) {
  const std::vector<double> values = Values(ToUnitRange(image));
  if (values.empty()) return 0;
  const double bright = Quantile(values, 0.99);
  if (!(bright > 0)) return 1;  // all black
  const double limit = threshold * bright;
  const auto dark =
      std::count_if(values.begin(), values.end(), [&](double v) { return v < limit; });
  return static_cast<double>(dark) / static_cast<double>(values.size());
}

double WassersteinDistance(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) throw InputError("Wasserstein distance of an empty sample");
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  // Both quantile functions on a common grid of probabilities (the larger sample's size).
  const std::size_t n = std::max(a.size(), b.size());
  const auto at = [&](const std::vector<double>& v, std::size_t i) {
    return v[std::min(v.size() - 1, i * v.size() / n)];
  };
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += std::abs(at(a, i) - at(b, i));
  return sum / static_cast<double>(n);
}

std::vector<double> GradientMagnitudes(const cv::Mat& image) {
  const cv::Mat unit = ToUnitRange(image);
  cv::Mat gx, gy, magnitude;
  cv::Sobel(unit, gx, CV_64F, 1, 0, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  cv::Sobel(unit, gy, CV_64F, 0, 1, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  cv::magnitude(gx, gy, magnitude);
  return Values(magnitude);
}

RealismComparison CompareRealism(const cv::Mat& real, const cv::Mat& synthetic) {
  if (real.size() != synthetic.size()) {
    throw InputError("realism statistics need images of the same size");
  }
  RealismComparison out;
  out.ssim = Ssim(synthetic, real);
  out.ssim_matlab = Ssim(synthetic, real, SsimOptions::Matlab());
  if (real.rows >= 32 && real.cols >= 32) {
    out.psd_slope_real = PowerSpectrumSlope(real);
    out.psd_slope_synthetic = PowerSpectrumSlope(synthetic);
    out.psd_slope_relative_error =
        out.psd_slope_real == 0
            ? 0
            : std::abs(out.psd_slope_synthetic - out.psd_slope_real) / std::abs(out.psd_slope_real);
  } else {
    // Too few frequencies between 4/N and 0.25 cycles/px for a slope.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    out.psd_slope_real = out.psd_slope_synthetic = out.psd_slope_relative_error = nan;
  }
  const std::vector<double> real_gradient = GradientMagnitudes(real);
  double mean_gradient = 0;
  for (const double g : real_gradient) mean_gradient += g;
  mean_gradient /= static_cast<double>(real_gradient.size());
  const double gradient_w1 = WassersteinDistance(real_gradient, GradientMagnitudes(synthetic));
  out.gradient_distance = mean_gradient > 0 ? gradient_w1 / mean_gradient : gradient_w1;
  out.shadow_fraction_real = ShadowFraction(real);
  out.shadow_fraction_synthetic = ShadowFraction(synthetic);
  out.brightness_distance =
      WassersteinDistance(Values(ToUnitRange(real)), Values(ToUnitRange(synthetic)));
  return out;
}

}  // namespace celestim
