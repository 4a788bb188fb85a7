// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/kernels.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <numbers>

#include "noise/noise_steps.h"

namespace celestim {
namespace {

// imgaussfilt's kernel written out: normalised exp(−(x² + y²)/(2σ²)) on integer offsets.
cv::Mat DefinitionGaussian(double sigma_v, double sigma_h, int rows, int cols) {
  cv::Mat k(rows, cols, CV_64FC1);
  double sum = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double y = r - (rows - 1) / 2.0;
      const double x = c - (cols - 1) / 2.0;
      k.at<double>(r, c) =
          std::exp(-(x * x) / (2 * sigma_h * sigma_h) - (y * y) / (2 * sigma_v * sigma_v));
      sum += k.at<double>(r, c);
    }
  }
  return k / sum;
}

// MATLAB's fspecial('motion', len, theta), transliterated line by line from fspecial.m
// (eps terms, the division by cos φ, rot90 / flipud and all).
cv::Mat MatlabMotionKernel(double p2, double p3) {
  const double eps = DBL_EPSILON;
  const double len = std::max(1.0, p2);
  const double half = (len - 1) / 2;
  double mod = std::fmod(p3, 180.0);
  if (mod < 0) mod += 180;
  const double phi = mod / 180 * std::numbers::pi;
  const double cosphi = std::cos(phi);
  const double sinphi = std::sin(phi);
  const double xsign = cosphi > 0 ? 1 : (cosphi < 0 ? -1 : 0);
  const double linewdt = 1;
  const double sx = std::trunc(half * cosphi + linewdt * xsign - len * eps);
  const double sy = std::trunc(half * sinphi + linewdt - len * eps);
  const int nx = static_cast<int>(std::lround(sx / xsign)) + 1;  // numel(0:xsign:sx)
  const int ny = static_cast<int>(sy) + 1;
  cv::Mat dist2line(ny, nx, CV_64FC1);
  for (int i = 0; i < ny; ++i) {
    for (int j = 0; j < nx; ++j) {
      const double x = j * xsign;
      const double y = i;
      double d = y * cosphi - x * sinphi;
      const double rad = std::sqrt(x * x + y * y);
      if (rad >= half && std::abs(d) <= linewdt) {
        const double x2lastpix = half - std::abs((x + d * sinphi) / cosphi);
        d = std::sqrt(d * d + x2lastpix * x2lastpix);
      }
      d = linewdt + eps - std::abs(d);
      dist2line.at<double>(i, j) = d < 0 ? 0 : d;
    }
  }
  // h = rot90(dist2line, 2); h(end + (1:end) - 1, end + (1:end) - 1) = dist2line;
  cv::Mat h = cv::Mat::zeros(2 * ny - 1, 2 * nx - 1, CV_64FC1);
  for (int i = 0; i < ny; ++i) {
    for (int j = 0; j < nx; ++j) h.at<double>(i, j) = dist2line.at<double>(ny - 1 - i, nx - 1 - j);
  }
  for (int i = 0; i < ny; ++i) {
    for (int j = 0; j < nx; ++j) h.at<double>(ny - 1 + i, nx - 1 + j) = dist2line.at<double>(i, j);
  }
  h = h / (cv::sum(h)[0] + eps * len * len);
  if (cosphi > 0) cv::flip(h, h, 0);
  return h;
}

// Correlation with replicate padding, written out (imfilter(I, h, 'replicate')).
cv::Mat ReplicateCorrelation(const cv::Mat& image, const cv::Mat& kernel) {
  cv::Mat out(image.size(), CV_64FC1);
  const int ar = kernel.rows / 2;
  const int ac = kernel.cols / 2;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      double sum = 0;
      for (int i = 0; i < kernel.rows; ++i) {
        for (int j = 0; j < kernel.cols; ++j) {
          const int rr = std::clamp(r + i - ar, 0, image.rows - 1);
          const int cc = std::clamp(c + j - ac, 0, image.cols - 1);
          sum += kernel.at<double>(i, j) * image.at<float>(rr, cc);
        }
      }
      out.at<double>(r, c) = sum;
    }
  }
  return out;
}

double MaxAbsDifference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat a64;
  cv::Mat b64;
  a.convertTo(a64, CV_64F);
  b.convertTo(b64, CV_64F);
  return cv::norm(a64, b64, cv::NORM_INF);
}

bool IsPointSymmetric(const cv::Mat& k) {
  for (int r = 0; r < k.rows; ++r) {
    for (int c = 0; c < k.cols; ++c) {
      if (k.at<double>(r, c) != k.at<double>(k.rows - 1 - r, k.cols - 1 - c)) return false;
    }
  }
  return true;
}

TEST(GaussianKernel, DefaultSizesFollowImgaussfilt) {
  EXPECT_EQ(DefaultGaussianFilterSize(0.5), 3);
  EXPECT_EQ(DefaultGaussianFilterSize(1.0), 5);
  EXPECT_EQ(DefaultGaussianFilterSize(2.0), 9);
  EXPECT_EQ(DefaultGaussianFilterSize(1.01), 7);
  EXPECT_EQ(DefaultGaussianFilterSize(0.0), 1);
}

TEST(GaussianKernel, MatchesDefinitionElementWise) {
  for (const double sigma : {0.5, 1.0, 2.0}) {
    const int size = DefaultGaussianFilterSize(sigma);
    const cv::Mat truth = DefinitionGaussian(sigma, sigma, size, size);
    const cv::Mat k2 = GaussianKernel2D(sigma, sigma, size, size);
    ASSERT_EQ(k2.size(), cv::Size(size, size)) << sigma;
    EXPECT_LT(MaxAbsDifference(k2, truth), 1e-9) << sigma;
    // The separable kernels the blur uses give the same 2-D kernel.
    const cv::Mat k1 = GaussianKernel1D(sigma, size);
    const cv::Mat outer = k1.t() * k1;
    EXPECT_LT(MaxAbsDifference(outer, truth), 1e-9) << sigma;
  }
}

TEST(GaussianKernel, AnisotropicAndExplicitSize) {
  const cv::Mat truth = DefinitionGaussian(1.0, 2.0, 5, 9);
  EXPECT_LT(MaxAbsDifference(GaussianKernel2D(1.0, 2.0, 5, 9), truth), 1e-9);
  const cv::Mat wide = DefinitionGaussian(0.5, 0.5, 7, 7);
  EXPECT_LT(MaxAbsDifference(GaussianKernel2D(0.5, 0.5, 7, 7), wide), 1e-9);
}

TEST(GaussianBlur, ImpulseResponseIsTheKernel) {
  for (const double sigma : {0.5, 1.0, 2.0}) {
    cv::Mat image = cv::Mat::zeros(31, 31, CV_32FC1);
    image.at<float>(15, 15) = 1;
    GaussianBlurOptions options;
    options.sigma_vertical_px = options.sigma_horizontal_px = sigma;
    const cv::Mat blurred = ApplyGaussianBlur(image, options);
    const int size = DefaultGaussianFilterSize(sigma);
    const cv::Mat truth = DefinitionGaussian(sigma, sigma, size, size);
    const cv::Rect centre(15 - size / 2, 15 - size / 2, size, size);
    EXPECT_LT(MaxAbsDifference(blurred(centre), truth), 1e-6) << sigma;
    EXPECT_NEAR(cv::sum(blurred)[0], 1.0, 1e-5);
  }
}

TEST(GaussianBlur, ReplicateBorders) {
  cv::Mat image(13, 17, CV_32FC1);
  cv::RNG rng(5);
  rng.fill(image, cv::RNG::UNIFORM, 0.0, 1.0);
  GaussianBlurOptions options;
  options.sigma_vertical_px = 2.0;
  options.sigma_horizontal_px = 1.0;
  const cv::Mat truth = ReplicateCorrelation(image, DefinitionGaussian(2.0, 1.0, 9, 5));
  EXPECT_LT(MaxAbsDifference(ApplyGaussianBlur(image, options), truth), 2e-6);
}

TEST(MotionKernel, ZeroAndNinetyDegreesAreExactlyOneOverLength) {
  for (const int len : {1, 3, 9, 15}) {
    const cv::Mat row = MotionKernel(len, 0);
    ASSERT_EQ(row.size(), cv::Size(len, 1)) << len;
    for (int c = 0; c < len; ++c) EXPECT_EQ(row.at<double>(0, c), 1.0 / len) << len;
    const cv::Mat column = MotionKernel(len, 90);
    ASSERT_EQ(column.size(), cv::Size(1, len)) << len;
    for (int r = 0; r < len; ++r) EXPECT_EQ(column.at<double>(r, 0), 1.0 / len) << len;
    // theta is taken modulo 180°, as MATLAB's mod(theta, 180).
    EXPECT_EQ(cv::norm(MotionKernel(len, 180), row, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(MotionKernel(len, -90), column, cv::NORM_INF), 0.0);
  }
}

TEST(MotionKernel, EvenLengthHasHalfWeightEnds) {
  const cv::Mat k = MotionKernel(8, 0);
  ASSERT_EQ(k.size(), cv::Size(9, 1));
  EXPECT_DOUBLE_EQ(k.at<double>(0, 0), 0.5 / 8);
  EXPECT_DOUBLE_EQ(k.at<double>(0, 8), 0.5 / 8);
  EXPECT_DOUBLE_EQ(k.at<double>(0, 4), 1.0 / 8);
}

TEST(MotionKernel, SumsToOneAndIsPointSymmetric) {
  for (const double len : {2.0, 3.0, 5.5, 9.0, 20.0}) {
    for (double theta = -170; theta <= 360; theta += 17.5) {
      const cv::Mat k = MotionKernel(len, theta);
      EXPECT_NEAR(cv::sum(k)[0], 1.0, 1e-12) << len << " " << theta;
      EXPECT_TRUE(IsPointSymmetric(k)) << len << " " << theta;
      EXPECT_EQ(k.rows % 2, 1);
      EXPECT_EQ(k.cols % 2, 1);
      double min_value = 0;
      cv::minMaxLoc(k, &min_value);
      EXPECT_GE(min_value, 0.0);
    }
  }
}

TEST(MotionKernel, MatchesMatlabTransliteration) {
  for (const double len : {2.0, 3.0, 7.0, 9.0, 10.0, 15.0, 4.5}) {
    for (const double theta :
         {10.0, 30.0, 45.0, 60.0, 89.0, 90.0, 100.0, 120.0, 135.0, 170.0, 215.0}) {
      const cv::Mat ours = MotionKernel(len, theta);
      const cv::Mat matlab = MatlabMotionKernel(len, theta);
      ASSERT_EQ(ours.size(), matlab.size()) << len << " " << theta;
      EXPECT_LT(MaxAbsDifference(ours, matlab), 1e-12) << len << " " << theta;
    }
  }
}

// Σ w t² along the segment, t = x cos θ + y sin θ with y up, against a uniform segment's L²/12.
TEST(MotionKernel, SecondMomentAlongSegmentMatchesLength) {
  for (const double theta : {30.0, 45.0}) {
    for (const double len : {9.0, 15.0, 21.0}) {
      const cv::Mat k = MotionKernel(len, theta);
      const double rad = theta / 180 * std::numbers::pi;
      double along = 0;
      double first = 0;
      for (int r = 0; r < k.rows; ++r) {
        for (int c = 0; c < k.cols; ++c) {
          const double x = c - k.cols / 2;
          const double y = k.rows / 2 - r;
          const double t = x * std::cos(rad) + y * std::sin(rad);
          along += k.at<double>(r, c) * t * t;
          first += k.at<double>(r, c) * t;
        }
      }
      const double segment = len * len / 12;
      EXPECT_NEAR(along / segment, 1.0, 0.05) << theta << " " << len;
      EXPECT_NEAR(first, 0.0, 1e-12);
    }
  }
}

TEST(MotionKernel, TiltsTowardsTopRight) {
  const cv::Mat k = MotionKernel(9, 45);
  // Row 0 is the top: the top-right corner carries weight, the top-left none.
  EXPECT_GT(k.at<double>(0, k.cols - 1), 0.0);
  EXPECT_EQ(k.at<double>(0, 0), 0.0);
}

TEST(MotionBlur, ImpulseResponseAndReplicateBorders) {
  cv::Mat impulse = cv::Mat::zeros(25, 25, CV_32FC1);
  impulse.at<float>(12, 12) = 1;
  MotionBlurOptions options;
  options.length_px = 9;
  options.angle_deg = 30;
  const cv::Mat kernel = MotionKernel(9, 30);
  const cv::Mat blurred = ApplyMotionBlur(impulse, options);
  const cv::Rect centre(12 - kernel.cols / 2, 12 - kernel.rows / 2, kernel.cols, kernel.rows);
  EXPECT_LT(MaxAbsDifference(blurred(centre), kernel), 1e-6);

  cv::Mat image(11, 14, CV_32FC1);
  cv::RNG rng(9);
  rng.fill(image, cv::RNG::UNIFORM, 0.0, 1.0);
  EXPECT_LT(MaxAbsDifference(ApplyMotionBlur(image, options), ReplicateCorrelation(image, kernel)),
            2e-6);
}

}  // namespace
}  // namespace celestim
