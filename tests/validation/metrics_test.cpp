// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "validation/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"

namespace celestim {
namespace {

cv::Mat Smooth(int width, int height, std::uint64_t seed) {
  cv::Mat image(height, width, CV_64F);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 3.0);
  cv::normalize(image, image, 0.05, 0.95, cv::NORM_MINMAX);
  return image;
}

// SSIM written out from Wang et al. 2004, window by window.
double NaiveSsim(const cv::Mat& x, const cv::Mat& y) {
  const int n = 11;
  const double sigma = 1.5, c1 = 1e-4, c2 = 9e-4;
  double w[11][11], w_sum = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      w[i][j] = std::exp(-((i - 5) * (i - 5) + (j - 5) * (j - 5)) / (2 * sigma * sigma));
      w_sum += w[i][j];
    }
  }
  double total = 0;
  int windows = 0;
  for (int r = 0; r + n <= x.rows; ++r) {
    for (int c = 0; c + n <= x.cols; ++c) {
      double mx = 0, my = 0;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          mx += w[i][j] / w_sum * x.at<double>(r + i, c + j);
          my += w[i][j] / w_sum * y.at<double>(r + i, c + j);
        }
      }
      double vx = 0, vy = 0, cxy = 0;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const double dx = x.at<double>(r + i, c + j) - mx, dy = y.at<double>(r + i, c + j) - my;
          vx += w[i][j] / w_sum * dx * dx;
          vy += w[i][j] / w_sum * dy * dy;
          cxy += w[i][j] / w_sum * dx * dy;
        }
      }
      const double l = (2 * mx * my + c1) / (mx * mx + my * my + c1);
      const double contrast = (2 * std::sqrt(vx * vy) + c2) / (vx + vy + c2);
      const double s = (cxy + c2 / 2) / (std::sqrt(vx * vy) + c2 / 2);
      total += l * contrast * s;
      ++windows;
    }
  }
  return total / windows;
}

TEST(Ssim, IdentityIsExactlyOneAndSymmetric) {
  const cv::Mat x = Smooth(64, 48, 1), y = Smooth(64, 48, 2);
  EXPECT_EQ(Ssim(x, x), 1.0);
  EXPECT_EQ(Ssim(x, y), Ssim(y, x));
  EXPECT_LT(Ssim(x, y), 0.9);
}

TEST(Ssim, MatchesTheDefinitionWithKnownNoise) {
  const cv::Mat x = Smooth(48, 40, 3);
  cv::Mat noise(x.size(), CV_64F);
  cv::RNG(4).fill(noise, cv::RNG::NORMAL, 0.0, 0.05);
  const cv::Mat y = x + noise;
  EXPECT_NEAR(Ssim(x, y), NaiveSsim(x, y), 1e-6);
  // 8-bit input: scaled to [0, 1] first.
  cv::Mat x8;
  x.convertTo(x8, CV_8U, 255.0);
  cv::Mat x8_unit;
  x8.convertTo(x8_unit, CV_64F, 1.0 / 255.0);
  EXPECT_NEAR(Ssim(x8, y), NaiveSsim(x8_unit, y), 1e-6);
}

TEST(Nrmse, IsEquationTwo) {
  const cv::Mat t = (cv::Mat_<double>(2, 2) << 0.1, 0.2, 0.3, 0.4);
  const cv::Mat f = (cv::Mat_<double>(2, 2) << 0.1, 0.0, 0.3, 0.8);
  // d = 4: sqrt((0.04 + 0.16) / 4) / 4.
  EXPECT_NEAR(Nrmse(t, f), std::sqrt(0.2 / 4) / 4, 1e-15);
  EXPECT_THROW(Nrmse(t, cv::Mat::zeros(3, 3, CV_64F)), InputError);
}

TEST(Ncc, FindsAPlantedTemplateAtIntegerAndSubpixelOffsets) {
  const cv::Mat scene = Smooth(200, 160, 5);
  const cv::Rect where(67, 41, 50, 40);
  const cv::Mat templ = scene(where).clone();
  cv::Mat noisy = scene.clone();
  cv::Mat noise(scene.size(), CV_64F);
  cv::RNG(6).fill(noise, cv::RNG::NORMAL, 0.0, 0.02);
  noisy += noise;
  const NccMatch match = MatchNcc(noisy, templ);
  EXPECT_EQ(match.offset_x, 67);
  EXPECT_EQ(match.offset_y, 41);
  EXPECT_GT(match.peak, 0.9);
  // Shift the image by (0.3, −0.25) px: the refined offset follows.
  cv::Mat shifted;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 0.3, 0, 1, -0.25);
  cv::warpAffine(scene, shifted, m, scene.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  const NccMatch sub = MatchNcc(shifted, templ);
  EXPECT_NEAR(sub.subpixel_x, 67.3, 0.1);
  EXPECT_NEAR(sub.subpixel_y, 40.75, 0.1);
  EXPECT_THROW(MatchNcc(noisy, cv::Mat::ones(5, 5, CV_64F)), InputError);
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

// Known white Gaussian noise on a flat field, a linear ramp and a smooth textured image, clear of
// clipping: the estimate is within 3 % of σ. A few sharp edges (1 % of the pixels) do not move it.
TEST(NoiseSigma, RecoversKnownGaussianNoiseAcrossScenes) {
  const int size = 256;
  cv::Mat flat(size, size, CV_64F, cv::Scalar(0.5));
  cv::Mat ramp(size, size, CV_64F);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) ramp.at<double>(y, x) = 0.2 + 0.5 * (x + y) / (2.0 * size);
  }
  cv::Mat edges = flat.clone();
  for (int y = 0; y < size; y += 100) edges.row(y).setTo(0.9);
  const cv::Mat smooth = Smooth(size, size, 5);
  for (double sigma : {0.002, 0.01, 0.03}) {
    for (const cv::Mat* base :
         std::initializer_list<const cv::Mat*>{&flat, &ramp, &edges, &smooth}) {
      cv::Mat noise(size, size, CV_64F);
      cv::RNG rng(17);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
      const double estimate = EstimateNoiseSigma(*base + noise);
      EXPECT_NEAR(estimate / sigma, 1.0, 0.03) << "σ " << sigma;
    }
  }
  EXPECT_LT(EstimateNoiseSigma(flat), 1e-12);
  EXPECT_EQ(EstimateNoiseSigma(cv::Mat(2, 2, CV_64F, cv::Scalar(0.5))), 0.0);
}

}  // namespace
}  // namespace celestim
