// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Realism statistics against known truths: the power-spectrum slope of noise synthesised with a
// chosen power law, the Wasserstein distance of shifted samples, shadow fractions of known
// images, and MATLAB's SSIM convention against a direct evaluation with replicated borders.

#include "validation/realism.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/errors.h"
#include "validation/metrics.h"

namespace celestim {
namespace {

// Gaussian noise whose power spectrum is f^β (radially), made in the Fourier domain.
cv::Mat PowerLawNoise(int size, double beta, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  cv::Mat spectrum(size, size, CV_64FC2);
  for (int y = 0; y < size; ++y) {
    const double fy = (y <= size / 2 ? y : y - size) / double(size);
    for (int x = 0; x < size; ++x) {
      const double fx = (x <= size / 2 ? x : x - size) / double(size);
      const double f = std::hypot(fx, fy);
      const double amplitude = f > 0 ? std::pow(f, beta / 2.0) : 0.0;
      spectrum.at<cv::Vec2d>(y, x) = {amplitude * normal(rng), amplitude * normal(rng)};
    }
  }
  cv::Mat field;
  cv::dft(spectrum, field, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  double lo = 0, hi = 0;
  cv::minMaxLoc(field, &lo, &hi);
  return (field - lo) / (hi - lo);  // [0, 1], float64
}

TEST(PowerSpectrumSlope, RecoversThePowerLawOfSynthesisedNoise) {
  for (const double beta : {-1.0, -2.0, -3.0}) {
    const double slope = PowerSpectrumSlope(PowerLawNoise(256, beta, 7));
    EXPECT_NEAR(slope, beta, 0.15) << "β = " << beta;
  }
  // Smoother is steeper: a blurred copy has a more negative slope.
  cv::Mat rough = PowerLawNoise(256, -2.0, 3), smooth;
  cv::GaussianBlur(rough, smooth, cv::Size(0, 0), 2.0);
  EXPECT_LT(PowerSpectrumSlope(smooth), PowerSpectrumSlope(rough) - 1.0);
  EXPECT_EQ(PowerSpectrumSlope(cv::Mat(64, 64, CV_64F, cv::Scalar(0.3))), 0.0);
  EXPECT_THROW(PowerSpectrumSlope(cv::Mat::zeros(16, 64, CV_64F)), InputError);
}

TEST(WassersteinDistance, IsTheShiftBetweenShiftedSamples) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> uniform;
  std::vector<double> a(1000), b(1000);
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = uniform(rng);
    b[i] = a[i] + 0.125;
  }
  std::shuffle(b.begin(), b.end(), rng);
  EXPECT_NEAR(WassersteinDistance(a, b), 0.125, 1e-12);
  EXPECT_NEAR(WassersteinDistance(a, a), 0.0, 0.0);
  // Samples of different sizes with the same distribution.
  EXPECT_NEAR(WassersteinDistance({0.0, 1.0}, {0.0, 0.0, 1.0, 1.0}), 0.0, 1e-15);
  EXPECT_THROW(WassersteinDistance({}, {1.0}), InputError);
}

TEST(ShadowFraction, CountsPixelsBelowATenthOfTheBrightLevel) {
  cv::Mat image(100, 100, CV_64F, cv::Scalar(0.6));
  image(cv::Rect(0, 0, 30, 100)).setTo(0.05);   // 0.05 < 0.1 × 0.6
  image(cv::Rect(30, 0, 10, 100)).setTo(0.07);  // 0.07 > 0.06: lit
  EXPECT_NEAR(ShadowFraction(image), 0.30, 1e-12);
  // Independent of exposure.
  EXPECT_NEAR(ShadowFraction(image * 0.5), 0.30, 1e-12);
  EXPECT_EQ(ShadowFraction(cv::Mat::zeros(8, 8, CV_64F)), 1.0);
}

// SSIM with replicated borders, evaluated pixel by pixel with explicit windows.
double DirectMatlabSsim(const cv::Mat& x, const cv::Mat& y) {
  const int r = 5;
  const double sigma = 1.5, c1 = 1e-4, c2 = 9e-4;
  std::vector<double> w(2 * r + 1);
  double wsum = 0;
  for (int i = -r; i <= r; ++i)
    wsum += w[static_cast<std::size_t>(i + r)] = std::exp(-i * i / (2 * sigma * sigma));
  for (double& v : w) v /= wsum;
  double total = 0;
  for (int row = 0; row < x.rows; ++row) {
    for (int col = 0; col < x.cols; ++col) {
      double mx = 0, my = 0, xx = 0, yy = 0, xy = 0;
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          const int rr = std::clamp(row + dy, 0, x.rows - 1),
                    cc = std::clamp(col + dx, 0, x.cols - 1);
          const double weight =
              w[static_cast<std::size_t>(dy + r)] * w[static_cast<std::size_t>(dx + r)];
          const double a = x.at<double>(rr, cc), b = y.at<double>(rr, cc);
          mx += weight * a;
          my += weight * b;
          xx += weight * a * a;
          yy += weight * b * b;
          xy += weight * a * b;
        }
      }
      const double vx = xx - mx * mx, vy = yy - my * my, cov = xy - mx * my;
      total += ((2 * mx * my + c1) * (2 * cov + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
    }
  }
  return total / static_cast<double>(x.total());
}

TEST(SsimMatlab, MatchesADirectEvaluationWithReplicatedBorders) {
  const cv::Mat a = PowerLawNoise(24, -2.0, 11), b = PowerLawNoise(24, -2.0, 12);
  const cv::Mat mixed = 0.7 * a + 0.3 * b;
  EXPECT_NEAR(Ssim(mixed, a, SsimOptions::Matlab()), DirectMatlabSsim(mixed, a), 1e-12);
  EXPECT_EQ(Ssim(a, a, SsimOptions::Matlab()), 1.0);
  // The two conventions differ only through the border.
  EXPECT_NE(Ssim(mixed, a, SsimOptions::Matlab()), Ssim(mixed, a));
  // Constant images: (2ab + C1) / (a² + b² + C1) in both conventions.
  const cv::Mat p(20, 20, CV_64F, cv::Scalar(0.2)), q(20, 20, CV_64F, cv::Scalar(0.5));
  const double expected = (2 * 0.2 * 0.5 + 1e-4) / (0.04 + 0.25 + 1e-4);
  EXPECT_NEAR(Ssim(p, q), expected, 1e-12);
  EXPECT_NEAR(Ssim(p, q, SsimOptions::Matlab()), expected, 1e-12);
}

TEST(CompareRealism, IdenticalFramesAreIdentical) {
  const cv::Mat a = PowerLawNoise(64, -2.5, 5);
  const RealismComparison same = CompareRealism(a, a);
  EXPECT_EQ(same.ssim, 1.0);
  EXPECT_EQ(same.ssim_matlab, 1.0);
  EXPECT_EQ(same.psd_slope_relative_error, 0.0);
  EXPECT_EQ(same.gradient_distance, 0.0);
  EXPECT_EQ(same.brightness_distance, 0.0);
  EXPECT_EQ(same.shadow_fraction_real, same.shadow_fraction_synthetic);
  // A blurred render of the same surface: steeper spectrum, smaller gradients.
  cv::Mat blurred;
  cv::GaussianBlur(a, blurred, cv::Size(0, 0), 1.5);
  const RealismComparison smooth = CompareRealism(a, blurred);
  EXPECT_LT(smooth.psd_slope_synthetic, smooth.psd_slope_real);
  EXPECT_GT(smooth.psd_slope_relative_error, 0.2);
  EXPECT_GT(smooth.gradient_distance, 0.3);
  EXPECT_THROW(CompareRealism(a, a(cv::Rect(0, 0, 32, 32))), InputError);
}

}  // namespace
}  // namespace celestim
