// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Cosmic-ray hits against their definition: hits per frame Poisson with mean rate · area · t
// (mean and variance over many frames), the charge of every hit laid on the detector (sum of the
// added electrons = Σ charge for tracks inside it), the hits read out through the sensor, and
// the Noise JSON block with its errors.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/errors.h"
#include "noise/noise_config.h"
#include "noise/noise_pipeline.h"

namespace celestim {
namespace {

NoiseOptions WithCosmicRays(double mean_hits, cv::Size size, double exposure_s) {
  NoiseOptions options;
  EmvaSensorOptions sensor;
  sensor.exposure_s = exposure_s;
  sensor.dark_noise_e = 0;
  sensor.gain_dn_per_e = 1;
  sensor.bit_depth = 16;
  sensor.full_well_e = 60000;
  options.sensor = sensor;
  CosmicRayOptions rays;
  rays.pixel_pitch_um = 10;
  const double area_cm2 = size.area() * 1e-6;  // (10 µm)² per pixel
  rays.rate_per_cm2_s = mean_hits / (area_cm2 * exposure_s);
  rays.length_min_px = 2;
  rays.length_max_px = 6;
  rays.charge_e_per_px = 500;
  options.cosmic_rays = rays;
  return options;
}

TEST(CosmicRays, HitsPerFrameArePoissonWithTheConfiguredMean) {
  const cv::Size size(64, 48);
  const NoiseOptions options = WithCosmicRays(3.0, size, 0.5);
  EXPECT_NEAR(options.cosmic_rays->MeanHits(size, 0.5), 3.0, 1e-12);
  const cv::Mat electrons = cv::Mat::zeros(size, CV_32FC1);
  const int frames = 600;
  double sum = 0, sum_squares = 0;
  for (int f = 0; f < frames; ++f) {
    const NoiseOutput out = ApplyNoise(electrons, options, static_cast<std::uint64_t>(f));
    const double n = static_cast<double>(out.record.cosmic_rays.size());
    sum += n;
    sum_squares += n * n;
  }
  const double mean = sum / frames, variance = sum_squares / frames - mean * mean;
  EXPECT_NEAR(mean, 3.0, 4 * std::sqrt(3.0 / frames));  // 4σ of the mean
  EXPECT_NEAR(variance / mean, 1.0, 0.2);               // Poisson: variance = mean
}

TEST(CosmicRays, EveryHitsChargeReachesTheDetector) {
  const cv::Size size(400, 300);
  NoiseOptions options = WithCosmicRays(20.0, size, 1.0);
  const cv::Mat electrons = cv::Mat::zeros(size, CV_32FC1);
  const NoiseOutput out = ApplyNoise(electrons, options, 7);
  ASSERT_GT(out.record.cosmic_rays.size(), 5u);
  double inside_e = 0;
  const cv::Rect2d detector(0, 0, size.width, size.height);
  for (const CosmicRayHit& hit : out.record.cosmic_rays) {
    EXPECT_NEAR(hit.charge_e,
                500 * std::hypot(hit.end_px.x - hit.start_px.x, hit.end_px.y - hit.start_px.y),
                1e-6);
    if (detector.contains(hit.start_px) && detector.contains(hit.end_px)) inside_e += hit.charge_e;
  }
  // Gain 1 DN/e⁻, no read noise, no offset: the DN are the electrons, Poisson-sampled; tracks
  // leaving the detector lose part of their charge, so bound from below by the inside ones.
  const double total_dn = cv::sum(out.image)[0];
  EXPECT_GT(total_dn, 0.97 * inside_e);
  double all_e = 0;
  for (const CosmicRayHit& hit : out.record.cosmic_rays) all_e += hit.charge_e;
  EXPECT_LT(total_dn, 1.03 * all_e);
  EXPECT_EQ(out.record.applied.front(), "cosmic_rays");
}

TEST(CosmicRays, TheNoiseJsonBlockNeedsASensorAndChecksItsFields) {
  const nlohmann::json ok = nlohmann::json::parse(R"({
    "sensor": {"exposure_s": 0.1},
    "cosmic_rays": {"rate_per_cm2_s": 5, "pixel_pitch_um": 5.5, "length_px": [0, 12],
                    "charge_e_per_px": 800}})");
  const NoiseOptions options = SampleNoiseOptions(ReadNoiseConfig(ok, "noise.json"), 0).options;
  ASSERT_TRUE(options.cosmic_rays);
  EXPECT_DOUBLE_EQ(options.cosmic_rays->pixel_pitch_um, 5.5);
  EXPECT_DOUBLE_EQ(options.cosmic_rays->length_max_px, 12);
  // Written back and read again, unchanged.
  const nlohmann::json back = NoiseOptionsToJson(options);
  EXPECT_EQ(back["cosmic_rays"]["charge_e_per_px"], 800);
  auto message = [](const char* text) {
    try {
      ReadNoiseConfig(nlohmann::json::parse(text), "noise.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(R"({"cosmic_rays": {"rate_per_cm2_s": 5}})")
                .find("noise.json: /cosmic_rays: needs a \"sensor\" block"),
            std::string::npos);
  EXPECT_NE(message(R"({"sensor": {}, "cosmic_rays": {"pixel_pitch_um": -1}})")
                .find("/cosmic_rays/pixel_pitch_um"),
            std::string::npos);
  // Zero rate: the step is skipped, not run.
  const nlohmann::json off = nlohmann::json::parse(
      R"({"sensor": {"exposure_s": 0.1}, "cosmic_rays": {"rate_per_cm2_s": 0}})");
  const NoiseOutput out = ApplyNoise(cv::Mat::zeros(8, 8, CV_32FC1),
                                     SampleNoiseOptions(ReadNoiseConfig(off, "n.json"), 0).options,
                                     1);
  EXPECT_EQ(out.record.skipped, std::vector<std::string>{"cosmic_rays"});
}

}  // namespace
}  // namespace celestim
