// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/noise_pipeline.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <opencv2/core/utility.hpp>

#include "test_inputs.h"

namespace celestim {
namespace {

// A disk with a saturated core on a dark background, like a rendered body.
cv::Mat BodyImage(int type, int side = 256) {
  cv::Mat out;
  testing::BodyIntensity(side, 1.3).convertTo(out, type, FullScaleOfType(type));
  return out;
}

NoiseOptions EveryStep() {
  NoiseOptions o = testing::EveryNoiseStep(1.2, 7, 20, 5);
  o.dead_buckets->rows = 1;
  o.dead_buckets->columns = 1;
  o.blooming->sigma_px = 4;
  return o;
}

TEST(NoisePipeline, EachStepActsOnThePreviousOutput) {
  for (const int type : {CV_8UC1, CV_16UC1, CV_32FC1}) {
    const cv::Mat image = BodyImage(type);
    const NoiseOptions o = EveryStep();
    const std::uint64_t seed = 99;
    const NoiseOutput chained = ApplyNoise(image, o, seed);
    // The same chain from the public step functions, one after the other.
    cv::Mat manual = ApplyGaussianBlur(image, *o.gaussian_blur);
    manual = ApplyMotionBlur(manual, *o.motion_blur);
    manual = ApplyGenericNoise(manual, *o.generic_noise, seed);
    manual = ApplyGamma(manual, *o.gamma);
    manual = ApplyBrightness(manual, *o.brightness);
    const DeadPixelsOutput dead = ApplyDeadPixels(manual, *o.dead_pixels, seed);
    const DeadBucketsOutput buckets = ApplyDeadBuckets(dead.image, *o.dead_buckets, seed);
    const BloomingOutput bloomed = ApplyBlooming(buckets.image, *o.blooming);
    const RadiationOutput rays = ApplyRadiationLines(bloomed.image, *o.radiation_lines, seed);
    ASSERT_EQ(chained.image.type(), type);
    EXPECT_EQ(cv::norm(chained.image, rays.image, cv::NORM_INF), 0.0) << type;
    EXPECT_EQ(chained.record.dead_pixels, dead.pixels);
    EXPECT_EQ(chained.record.dead_rows, buckets.rows);
    EXPECT_EQ(chained.record.blooming_pixels, bloomed.blooming_pixels);
    EXPECT_EQ(chained.record.radiation_lines.size(), 5u);
    EXPECT_EQ(chained.record.applied,
              (std::vector<std::string>{"gaussian_blur",
                                        "motion_blur",
                                        "generic_noise",
                                        "gamma",
                                        "brightness",
                                        "dead_pixels",
                                        "dead_buckets",
                                        "blooming",
                                        "radiation_lines"}));
  }
}

TEST(NoisePipeline, BlursReachTheOutputUnlikeCortosPort) {
  // CORTO's Python port applies the generic noise to the original image, dropping both blurs.
  cv::Mat image(64, 64, CV_8UC1);
  for (int r = 0; r < 64; ++r) {
    for (int c = 0; c < 64; ++c) image.at<uint8_t>(r, c) = ((r / 8 + c / 8) % 2) ? 200 : 50;
  }
  NoiseOptions o;
  o.gaussian_blur = GaussianBlurOptions{};
  o.gaussian_blur->sigma_vertical_px = o.gaussian_blur->sigma_horizontal_px = 2;
  o.generic_noise = GenericNoiseOptions{};
  o.generic_noise->variance = 1e-4;
  const cv::Mat ours = ApplyNoise(image, o, 5).image;
  const cv::Mat corto_bug = ApplyGenericNoise(image, *o.generic_noise, 5);
  const cv::Mat chained =
      ApplyGenericNoise(ApplyGaussianBlur(image, *o.gaussian_blur), *o.generic_noise, 5);
  EXPECT_EQ(cv::norm(ours, chained, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(ours, corto_bug, cv::NORM_INF), 50.0);
}

TEST(NoisePipeline, ZeroStrengthStepsAreSkippedNotRun) {
  // A float pixel above 1 survives a skipped imnoise; a run, however weak, clips it.
  cv::Mat image(8, 8, CV_32FC1, cv::Scalar(0.5));
  image.at<float>(3, 3) = 1.5f;
  NoiseOptions o;
  o.generic_noise = GenericNoiseOptions{};
  o.generic_noise->mean = 0;
  o.generic_noise->variance = 0;
  o.gaussian_blur = GaussianBlurOptions{};
  o.gaussian_blur->sigma_vertical_px = o.gaussian_blur->sigma_horizontal_px = 0;
  o.motion_blur = MotionBlurOptions{};
  o.motion_blur->length_px = 1;
  o.gamma = GammaOptions{};
  o.dead_pixels = DeadPixelsOptions{};
  o.blooming = BloomingOptions{};
  o.blooming->amplitude = 0;
  o.radiation_lines = RadiationOptions{};
  o.radiation_lines->count = 0;
  const NoiseOutput skipped = ApplyNoise(image, o, 1);
  EXPECT_EQ(skipped.image.at<float>(3, 3), 1.5f);
  EXPECT_EQ(cv::norm(skipped.image, image, cv::NORM_INF), 0.0);
  EXPECT_TRUE(skipped.record.applied.empty());
  EXPECT_EQ(skipped.record.skipped,
            (std::vector<std::string>{"gaussian_blur",
                                      "motion_blur",
                                      "generic_noise",
                                      "gamma",
                                      "dead_pixels",
                                      "blooming",
                                      "radiation_lines"}));
  o.generic_noise->variance = 1e-12;
  EXPECT_EQ(ApplyNoise(image, o, 1).image.at<float>(3, 3), 1.0f);
}

TEST(NoisePipeline, BitIdenticalOnAnyThreadCount) {
  const cv::Mat image = BodyImage(CV_16UC1, 512);
  const NoiseOptions o = EveryStep();
  cv::Mat one, two, all;
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  tbb::task_arena(1).execute([&] { one = ApplyNoise(image, o, 7).image; });
  cv::setNumThreads(opencv_threads);
  tbb::task_arena(2).execute([&] { two = ApplyNoise(image, o, 7).image; });
  all = ApplyNoise(image, o, 7).image;
  EXPECT_EQ(cv::norm(one, two, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(one, all, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(one, ApplyNoise(image, o, 8).image, cv::NORM_INF), 0.0);
}

TEST(NoisePipeline, SensorTurnsElectronsIntoDnOfItsBitDepth) {
  const cv::Mat electrons = BodyImage(CV_32FC1) * 20000;
  NoiseOptions o;
  o.gaussian_blur = GaussianBlurOptions{};
  o.sensor = EmvaSensorOptions{};
  o.sensor->bit_depth = 12;
  o.sensor->gain_dn_per_e = 0.2;  // 20000 e⁻ → 4000 DN
  o.dead_buckets = DeadBucketsOptions{};
  o.dead_buckets->rows = 2;
  o.dead_buckets->value = 1;
  const NoiseOutput out = ApplyNoise(electrons, o, 3);
  ASSERT_EQ(out.image.type(), CV_16UC1);
  EXPECT_EQ(out.full_scale, 4095);
  double hi = 0;
  cv::minMaxLoc(out.image, nullptr, &hi);
  EXPECT_EQ(hi, 4095);  // a saturated bucket is 2^12 − 1, not 65535
  for (const int r : out.record.dead_rows) EXPECT_EQ(cv::countNonZero(out.image.row(r) != 4095), 0);
  EXPECT_EQ(out.record.applied,
            (std::vector<std::string>{"gaussian_blur", "sensor", "dead_buckets"}));
  EXPECT_THROW(ApplyNoise(BodyImage(CV_16UC1), o, 3), InputError);
}

TEST(NoisePipeline, EmptyOptionsCopyTheImage) {
  const cv::Mat image = BodyImage(CV_8UC1, 32);
  const NoiseOutput out = ApplyNoise(image, NoiseOptions{}, 0);
  EXPECT_EQ(cv::norm(out.image, image, cv::NORM_INF), 0.0);
  EXPECT_NE(out.image.data, image.data);
  EXPECT_EQ(out.full_scale, 255);
}

}  // namespace
}  // namespace celestim
