// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/noise_steps.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <set>

#include "noise/kernels.h"

namespace celestim {
namespace {

constexpr int kSide = 1024;  // 1024² images: 1 % tolerances are ≥ 5 standard errors
constexpr double kPixels = double(kSide) * kSide;

cv::Mat Constant(int type, double intensity, int side = kSide) {
  return cv::Mat(side, side, type, cv::Scalar(intensity * FullScaleOfType(type)));
}

// Mean and population variance on the [0, 1] scale.
std::pair<double, double> Stats(const cv::Mat& image) {
  cv::Mat values;
  image.convertTo(values, CV_64F, 1.0 / FullScaleOfType(image.type()));
  cv::Scalar mean, stddev;
  cv::meanStdDev(values, mean, stddev);
  return {mean[0], stddev[0] * stddev[0]};
}

double CountEqual(const cv::Mat& image, double value) { return cv::countNonZero(image == value); }

// MATLAB's round: half away from zero.
double MatlabRound(double v) { return std::round(v); }

TEST(GenericNoise, GaussianMeanAndVarianceOnConstantImage) {
  GenericNoiseOptions options;
  options.mean = 0.05;
  options.variance = 0.002;  // σ = 0.045: the 0.45 level is 10σ from both clipping bounds
  for (const int type : {CV_32FC1, CV_16UC1, CV_8UC1}) {
    const cv::Mat image = Constant(type, 0.4);  // 102 DN, 26214 DN: exact in every type
    const double level = Stats(image).first;
    ASSERT_NEAR(level, 0.4, 1e-7);
    const cv::Mat noisy = ApplyGenericNoise(image, options, 1);
    ASSERT_EQ(noisy.type(), type);
    const auto [mean, variance] = Stats(noisy);
    // 8-bit rounding adds 1/12 DN² (1.3e-6) to the variance.
    const double quantisation = type == CV_8UC1 ? 1.0 / 12 / (255.0 * 255) : 0;
    EXPECT_NEAR(mean, level + options.mean, 0.01 * (level + options.mean)) << type;
    EXPECT_NEAR(variance, options.variance + quantisation, 0.01 * options.variance) << type;
    // The statistical tolerance (5 standard errors) is tighter still.
    EXPECT_NEAR(mean, level + options.mean, 5 * std::sqrt(options.variance / kPixels)) << type;
    EXPECT_NEAR(
        variance, options.variance + quantisation, 5 * std::sqrt(2 / kPixels) * options.variance)
        << type;
  }
}

TEST(GenericNoise, GaussianClipsToUnitRange) {
  GenericNoiseOptions options;
  options.variance = 0.01;
  const cv::Mat noisy = ApplyGenericNoise(Constant(CV_32FC1, 0.95, 256), options, 2);
  double lo = 0, hi = 0;
  cv::minMaxLoc(noisy, &lo, &hi);
  EXPECT_EQ(hi, 1.0);
  EXPECT_GE(lo, 0.0);
  // P(0.95 + 0.1 Z > 1) = P(Z > 0.5) = 0.3085 of the pixels sit at exactly 1.
  const double at_one = CountEqual(noisy, 1.0) / (256.0 * 256);
  EXPECT_NEAR(at_one, 0.3085, 5 * std::sqrt(0.3085 * 0.6915 / (256.0 * 256)));
}

TEST(GenericNoise, SaltAndPepperDensity) {
  for (const double density : {0.05, 0.2, 0.5}) {
    GenericNoiseOptions options;
    options.type = GenericNoiseType::kSaltPepper;
    options.density = density;
    const cv::Mat noisy = ApplyGenericNoise(Constant(CV_8UC1, 128.0 / 255), options, 3);
    const double pepper = CountEqual(noisy, 0) / kPixels;
    const double salt = CountEqual(noisy, 255) / kPixels;
    EXPECT_EQ(CountEqual(noisy, 128) + CountEqual(noisy, 0) + CountEqual(noisy, 255), kPixels);
    // Within 1 % of the density, or 5 binomial standard errors where those are wider (d = 0.05:
    // 2.2 %), each half within 5 standard errors.
    const double sigma = std::sqrt(density * (1 - density) / kPixels);
    EXPECT_NEAR(salt + pepper, density, std::max(0.01 * density, 5 * sigma)) << density;
    const double half_sigma = std::sqrt(density / 2 * (1 - density / 2) / kPixels);
    EXPECT_NEAR(salt, density / 2, 5 * half_sigma) << density;
    EXPECT_NEAR(pepper, density / 2, 5 * half_sigma) << density;
  }
  // d = 0.2 and 0.5: 1 % is at least 5 standard errors.
  GenericNoiseOptions options;
  options.type = GenericNoiseType::kSaltPepper;
  options.density = 0.2;
  options.salt_fraction = 0.8;
  const cv::Mat noisy = ApplyGenericNoise(Constant(CV_16UC1, 0.5), options, 4);
  const double salt = CountEqual(noisy, 65535) / kPixels;
  EXPECT_NEAR(salt, 0.16, 5 * std::sqrt(0.16 * 0.84 / kPixels));
}

TEST(GenericNoise, SpeckleIsUniformMultiplicative) {
  GenericNoiseOptions options;
  options.type = GenericNoiseType::kSpeckle;
  options.variance = 0.01;
  const cv::Mat noisy = ApplyGenericNoise(Constant(CV_32FC1, 0.5), options, 5);
  const auto [mean, variance] = Stats(noisy);
  const double expected = 0.25 * options.variance;  // Var(I·n) = I² v
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(expected / kPixels));
  // A uniform variable has μ4 = 9v²/5: Var(s²) = 0.8 v²/n.
  EXPECT_NEAR(variance, expected, 5 * std::sqrt(0.8 / kPixels) * expected);
  double lo = 0, hi = 0;
  cv::minMaxLoc(noisy, &lo, &hi);
  const double half_width = 0.5 * std::sqrt(3 * options.variance);
  EXPECT_GE(lo, 0.5 - half_width - 1e-7);
  EXPECT_LE(hi, 0.5 + half_width + 1e-7);
  EXPECT_LT(lo, 0.5 - 0.99 * half_width);
}

TEST(GenericNoise, PoissonUsesCountsAsMatlabDoes) {
  GenericNoiseOptions options;
  options.type = GenericNoiseType::kPoisson;
  // Integer images: the DN are the means.
  for (const auto& [type, dn] : {std::pair{CV_8UC1, 100.0}, std::pair{CV_16UC1, 1000.0}}) {
    const cv::Mat noisy =
        ApplyGenericNoise(Constant(type, dn / FullScaleOfType(type), 512), options, 6);
    cv::Mat values;
    noisy.convertTo(values, CV_64F);
    cv::Scalar mean, stddev;
    cv::meanStdDev(values, mean, stddev);
    const double n = 512.0 * 512;
    EXPECT_NEAR(mean[0], dn, 5 * std::sqrt(dn / n)) << type;
    EXPECT_NEAR(stddev[0] * stddev[0], dn, 5 * std::sqrt((dn + 2 * dn * dn) / n)) << type;
  }
  // Float (single-precision) images: scaled by 1e6 as MATLAB's imnoise does for single, so
  // variance I / 1e6.
  {
    const auto [mean, variance] =
        Stats(ApplyGenericNoise(Constant(CV_32FC1, 0.5, 512), options, 7));
    const double n = 512.0 * 512;
    EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(0.5 / 1e6 / n));
    EXPECT_NEAR(variance, 0.5 / 1e6, 5 * std::sqrt(2.0 / n) * 0.5 / 1e6);
  }
  // Or scaled to counts given by the user: variance I / counts.
  options.counts_at_full_scale = 1000;
  const auto [mean, variance] = Stats(ApplyGenericNoise(Constant(CV_32FC1, 0.5, 512), options, 8));
  const double n = 512.0 * 512;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(0.5 / 1000 / n));
  EXPECT_NEAR(variance, 0.5 / 1000, 5 * std::sqrt((500 + 2 * 500.0 * 500) / n) / 1e6);
}

TEST(GenericNoise, SameSeedSameImageOnAnyThreadCount) {
  GenericNoiseOptions options;
  options.variance = 0.02;
  const cv::Mat image = Constant(CV_16UC1, 0.4, 300);
  cv::Mat one, two, all;
  tbb::task_arena(1).execute([&] { one = ApplyGenericNoise(image, options, 77); });
  tbb::task_arena(2).execute([&] { two = ApplyGenericNoise(image, options, 77); });
  all = ApplyGenericNoise(image, options, 77);
  EXPECT_EQ(cv::norm(one, two, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(one, all, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(one, ApplyGenericNoise(image, options, 78), cv::NORM_INF), 0.0);
}

TEST(Gamma, MatchesImadjustOnEveryCode) {
  GammaOptions options;
  options.gamma = 0.5;
  cv::Mat ramp8(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp8.at<uint8_t>(i) = static_cast<uint8_t>(i);
  const cv::Mat out8 = ApplyGamma(ramp8, options);
  for (int i = 0; i < 256; ++i) {
    EXPECT_EQ(out8.at<uint8_t>(i), MatlabRound(255 * std::pow(i / 255.0, 0.5))) << i;
  }
  options.gamma = 2.2;
  options.low_in = 0.2;
  options.high_in = 0.8;
  options.low_out = 0.1;
  options.high_out = 0.9;
  cv::Mat ramp16(1, 65536, CV_16UC1);
  for (int i = 0; i < 65536; ++i) ramp16.at<uint16_t>(i) = static_cast<uint16_t>(i);
  const cv::Mat out16 = ApplyGamma(ramp16, options);
  for (int i = 0; i < 65536; i += 97) {
    const double x = std::clamp(i / 65535.0, 0.2, 0.8);
    const double y = 0.1 + 0.8 * std::pow((x - 0.2) / 0.6, 2.2);
    EXPECT_EQ(out16.at<uint16_t>(i), MatlabRound(65535 * y)) << i;
  }
}

TEST(Gamma, FloatAndInvertedOutput) {
  cv::Mat ramp(1, 11, CV_32FC1);
  for (int i = 0; i < 11; ++i) ramp.at<float>(i) = i / 10.0f;
  GammaOptions options;
  options.gamma = 1.5;
  const cv::Mat out = ApplyGamma(ramp, options);
  for (int i = 0; i < 11; ++i) EXPECT_FLOAT_EQ(out.at<float>(i), std::pow(i / 10.0f, 1.5f));
  options.gamma = 1;
  options.low_out = 1;
  options.high_out = 0;
  const cv::Mat inverted = ApplyGamma(ramp, options);
  for (int i = 0; i < 11; ++i) EXPECT_NEAR(inverted.at<float>(i), 1 - i / 10.0, 1e-7);
}

TEST(Brightness, GainClipsToFullScale) {
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(i) = static_cast<uint8_t>(i);
  BrightnessOptions options;
  options.gain = 1.33;
  const cv::Mat out = ApplyBrightness(ramp, options);
  for (int i = 0; i < 256; ++i) {
    EXPECT_EQ(out.at<uint8_t>(i), std::min(255.0, MatlabRound(1.33 * i))) << i;
  }
}

TEST(DeadPixels, RandomAndListedPixels) {
  const cv::Mat image = Constant(CV_8UC1, 0.5, 64);
  DeadPixelsOptions options;
  options.count = 50;
  options.pixels = {{3, 5}, {63, 0}};
  const DeadPixelsOutput out = ApplyDeadPixels(image, options, 9);
  ASSERT_EQ(out.pixels.size(), 52u);
  EXPECT_EQ(out.pixels[0], cv::Point(3, 5));
  EXPECT_EQ(out.pixels[1], cv::Point(63, 0));
  std::set<std::pair<int, int>> distinct;
  for (const cv::Point& p : out.pixels) distinct.insert({p.x, p.y});
  const double zeros = CountEqual(out.image, 0);
  EXPECT_EQ(zeros, static_cast<double>(distinct.size()));
  for (const cv::Point& p : out.pixels) EXPECT_EQ(out.image.at<uint8_t>(p), 0);
  // The 50 random pixels are distinct among themselves.
  std::set<std::pair<int, int>> random([&] {
    std::set<std::pair<int, int>> s;
    for (std::size_t i = 2; i < out.pixels.size(); ++i)
      s.insert({out.pixels[i].x, out.pixels[i].y});
    return s;
  }());
  EXPECT_EQ(random.size(), 50u);

  options.value = 1;  // hot pixels, as CORTO sets them
  options.count = 0;
  EXPECT_EQ(ApplyDeadPixels(image, options, 9).image.at<uint8_t>(5, 3), 255);
  options.pixels = {{64, 0}};
  EXPECT_THROW(ApplyDeadPixels(image, options, 9), InputError);
}

TEST(DeadBuckets, RemovesExactlyTheConfiguredRowsAndColumns) {
  const cv::Mat image = Constant(CV_8UC1, 0.5, 100)(cv::Rect(0, 0, 80, 100)).clone();
  DeadBucketsOptions options;
  options.rows = 3;
  options.columns = 5;
  options.random = 4;
  const DeadBucketsOutput out = ApplyDeadBuckets(image, options, 10);
  EXPECT_EQ(out.rows.size() + out.columns.size(), 12u);
  EXPECT_GE(out.rows.size(), 3u);
  EXPECT_GE(out.columns.size(), 5u);
  int dead_rows = 0;
  for (int r = 0; r < out.image.rows; ++r) dead_rows += cv::countNonZero(out.image.row(r)) == 0;
  int dead_columns = 0;
  for (int c = 0; c < out.image.cols; ++c) dead_columns += cv::countNonZero(out.image.col(c)) == 0;
  EXPECT_EQ(dead_rows, static_cast<int>(out.rows.size()));
  EXPECT_EQ(dead_columns, static_cast<int>(out.columns.size()));
  // Every other pixel is untouched.
  const double dead_pixels = out.rows.size() * 80.0 + out.columns.size() * 100.0 -
                             double(out.rows.size() * out.columns.size());
  EXPECT_EQ(CountEqual(out.image, 128), 8000 - dead_pixels);

  options.rows = 101;
  EXPECT_THROW(ApplyDeadBuckets(image, options, 10), InputError);
}

TEST(DeadBuckets, RowProbabilitySplitsRandomBuckets) {
  DeadBucketsOptions options;
  options.random = 40;
  options.row_probability = 1.0;
  options.value = 1.0;
  const DeadBucketsOutput out = ApplyDeadBuckets(Constant(CV_16UC1, 0.2, 64), options, 11);
  EXPECT_EQ(out.rows.size(), 40u);
  EXPECT_TRUE(out.columns.empty());
  for (const int r : out.rows) EXPECT_EQ(cv::countNonZero(out.image.row(r) != 65535), 0);
}

TEST(Blooming, HaloFromSaturatedPixels) {
  cv::Mat image = cv::Mat::zeros(101, 101, CV_8UC1);
  image(cv::Rect(49, 49, 3, 3)).setTo(255);
  image.at<uint8_t>(10, 10) = 200;  // not saturated: does not bloom
  BloomingOptions options;
  options.sigma_px = 3;
  const BloomingOutput out = ApplyBlooming(image, options);
  EXPECT_EQ(out.blooming_pixels, 9);
  // Truth: the mask blurred with imgaussfilt's kernel (σ = 3: 13 × 13), peak rescaled to 1.
  cv::Mat mask = cv::Mat::zeros(101, 101, CV_64FC1);
  mask(cv::Rect(49, 49, 3, 3)).setTo(1.0);
  const cv::Mat kernel = GaussianKernel2D(3, 3, 13, 13);
  cv::Mat halo = cv::Mat::zeros(101, 101, CV_64FC1);
  for (int r = 0; r < 101; ++r) {
    for (int c = 0; c < 101; ++c) {
      for (int i = 0; i < 13; ++i) {
        for (int j = 0; j < 13; ++j) {
          halo.at<double>(r, c) +=
              kernel.at<double>(i, j) *
              mask.at<double>(std::clamp(r + i - 6, 0, 100), std::clamp(c + j - 6, 0, 100));
        }
      }
    }
  }
  double peak = 0;
  cv::minMaxLoc(halo, nullptr, &peak);
  int mismatches = 0;
  for (int r = 0; r < 101; ++r) {
    for (int c = 0; c < 101; ++c) {
      const double expected = std::min(
          255.0, MatlabRound(image.at<uint8_t>(r, c) + 255 * halo.at<double>(r, c) / peak));
      mismatches += std::abs(out.image.at<uint8_t>(r, c) - expected) > 0;
      ASSERT_LE(std::abs(out.image.at<uint8_t>(r, c) - expected), 1) << r << " " << c;
    }
  }
  EXPECT_LT(mismatches, 5);  // float rounding at exact halves only
  EXPECT_EQ(out.image.at<uint8_t>(10, 10), 200);
  EXPECT_EQ(out.image.at<uint8_t>(50, 58), MatlabRound(255 * halo.at<double>(50, 58) / peak));
}

TEST(Blooming, NothingToBloom) {
  const cv::Mat image = Constant(CV_16UC1, 0.9, 32);
  const BloomingOutput out = ApplyBlooming(image, BloomingOptions{});
  EXPECT_EQ(out.blooming_pixels, 0);
  EXPECT_EQ(cv::norm(out.image, image, cv::NORM_INF), 0.0);
  BloomingOptions low;
  low.threshold = 0.9;
  EXPECT_EQ(ApplyBlooming(image, low).blooming_pixels, 32 * 32);
}

double DistanceToSegment(const cv::Point2d& p, const RadiationLine& line) {
  const cv::Point2d d = line.end_px - line.start_px;
  const double length2 = d.dot(d);
  const double t = length2 > 0 ? std::clamp((p - line.start_px).dot(d) / length2, 0.0, 1.0) : 0.0;
  const cv::Point2d q = line.start_px + t * d;
  return std::hypot(p.x - q.x, p.y - q.y);
}

TEST(RadiationLines, SaturateOnlyAlongTheirSegments) {
  for (const double width : {1.0, 3.0}) {
    const cv::Mat image = cv::Mat::zeros(150, 200, CV_8UC1);
    RadiationOptions options;
    options.count = 20;
    options.length_min_px = 5;
    options.length_max_px = 60;
    options.width_px = width;
    const RadiationOutput out = ApplyRadiationLines(image, options, 12);
    ASSERT_EQ(out.lines.size(), 20u);
    int set = 0;
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) {
        const cv::Point2d centre(c + 0.5, r + 0.5);
        double nearest = 1e9;
        for (const RadiationLine& line : out.lines)
          nearest = std::min(nearest, DistanceToSegment(centre, line));
        const int value = out.image.at<uint8_t>(r, c);
        ASSERT_TRUE(value == 0 || value == 255);
        if (value == 255) {
          ++set;
          ASSERT_LE(nearest, width / 2 + 1e-9) << r << " " << c;
        } else {
          ASSERT_GT(nearest, width / 2 - 1e-9) << r << " " << c;
        }
      }
    }
    EXPECT_GT(set, 0);
    for (const RadiationLine& line : out.lines) {
      const double length =
          std::hypot(line.end_px.x - line.start_px.x, line.end_px.y - line.start_px.y);
      EXPECT_GE(length, 5 - 1e-9);
      EXPECT_LE(length, 60 + 1e-9);
      EXPECT_GE(line.start_px.x, 0);
      EXPECT_LT(line.start_px.x, 200);
      EXPECT_GE(line.start_px.y, 0);
      EXPECT_LT(line.start_px.y, 150);
    }
  }
}

TEST(RadiationLines, IntensityRange) {
  RadiationOptions options;
  options.count = 30;
  options.intensity_min = 0.3;
  options.intensity_max = 0.6;
  const RadiationOutput out = ApplyRadiationLines(cv::Mat::zeros(64, 64, CV_32FC1), options, 13);
  for (const RadiationLine& line : out.lines) {
    EXPECT_GE(line.intensity, 0.3);
    EXPECT_LE(line.intensity, 0.6);
  }
  double hi = 0;
  cv::minMaxLoc(out.image, nullptr, &hi);
  EXPECT_LE(hi, 0.6 + 1e-7);
  EXPECT_GT(hi, 0.3);
}

TEST(NoiseSteps, RejectUnsupportedImages) {
  EXPECT_THROW(ApplyGaussianBlur(cv::Mat(4, 4, CV_64FC1, 0.0), {}), InputError);
  EXPECT_THROW(ApplyGaussianBlur(cv::Mat(4, 4, CV_8UC3), {}), InputError);
  EXPECT_THROW(ApplyGaussianBlur(cv::Mat(), {}), InputError);
}

TEST(NoiseSteps, ChecksNameTheField) {
  GaussianBlurOptions blur;
  blur.sigma_vertical_px = -1;
  try {
    blur.Check();
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "sigma_px");
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos);
  }
  GenericNoiseOptions noise;
  noise.variance = std::nan("");
  try {
    noise.Check();
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "variance");
  }
  RadiationOptions radiation;
  radiation.length_min_px = 30;
  radiation.length_max_px = 20;
  try {
    radiation.Check();
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "length_px/1");
  }
  GammaOptions gamma;
  gamma.gamma = 0;
  EXPECT_THROW(gamma.Check(), OptionError);
}

TEST(NoiseSteps, TypesArePreserved) {
  for (const int type : {CV_8UC1, CV_16UC1, CV_32FC1}) {
    const cv::Mat image = Constant(type, 0.3, 16);
    EXPECT_EQ(ApplyGaussianBlur(image, {}).type(), type);
    EXPECT_EQ(ApplyMotionBlur(image, {}).type(), type);
    EXPECT_EQ(ApplyGenericNoise(image, {}, 1).type(), type);
    EXPECT_EQ(ApplyGamma(image, {}).type(), type);
    EXPECT_EQ(ApplyBlooming(image, {}).image.type(), type);
    // A constant image stays constant under both blurs (replicate borders).
    EXPECT_EQ(cv::norm(ApplyGaussianBlur(image, {}), image, cv::NORM_INF), 0.0);
  }
}

}  // namespace
}  // namespace celestim
