// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Dead and hot pixel maps: a dead pixel reads the sensor's offset alone, a hot pixel's mean DN
// grows by K · hot · t_exp (over many frames), others are untouched; maps are found beside the
// Noise JSON, must fit the image, and need a sensor.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/errors.h"
#include "core/image_io.h"
#include "noise/noise_config.h"
#include "noise/noise_pipeline.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

class PixelDefects : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("celestim_defects_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    cv::Mat dead = cv::Mat::zeros(16, 16, CV_8UC1);
    dead.at<unsigned char>(3, 4) = 255;
    dead.at<unsigned char>(10, 11) = 1;  // any nonzero value is dead
    WritePng((dir_ / "dead.png").string(), dead);
    cv::Mat hot = cv::Mat::zeros(16, 16, CV_32FC1);
    hot.at<float>(7, 2) = 2000;  // e⁻/s
    WriteFloatTiff((dir_ / "hot.tiff").string(), hot);
  }
  void TearDown() override { fs::remove_all(dir_); }

  NoiseOptions Options(const std::string& blocks) const {
    const std::string file = (dir_ / "noise.json").string();
    std::ofstream(file) << blocks;
    return SampleNoiseOptions(LoadNoiseConfig(file), 0).options;
  }

  fs::path dir_;
};

constexpr const char* kSensor =
    R"("sensor": {"gain_dn_per_e": 1, "dark_noise_e": 0, "dark_offset_dn": 10,
                  "exposure_s": 0.5, "bit_depth": 16, "full_well_e": 60000})";

TEST_F(PixelDefects, DeadReadTheOffsetHotGainTheirDarkChargeOthersAreUntouched) {
  const NoiseOptions options = Options(std::string("{") + kSensor +
                                       R"(, "pixel_defects": {"dead_map": "dead.png",
                                                               "hot_map": "hot.tiff"}})");
  const cv::Mat electrons(16, 16, CV_32FC1, cv::Scalar(1000));
  double hot_sum = 0, normal_sum = 0;
  const int frames = 200;
  for (int f = 0; f < frames; ++f) {
    const NoiseOutput out = ApplyNoise(electrons, options, static_cast<std::uint64_t>(f));
    EXPECT_EQ(out.image.at<std::uint16_t>(3, 4), 10);
    EXPECT_EQ(out.image.at<std::uint16_t>(10, 11), 10);
    hot_sum += out.image.at<std::uint16_t>(7, 2);
    normal_sum += out.image.at<std::uint16_t>(8, 8);
    if (f == 0) {
      EXPECT_EQ(out.record.pixel_defects.dead, 2);
      EXPECT_EQ(out.record.pixel_defects.hot, 1);
    }
  }
  // Poisson means 1000 + 2000 · 0.5 = 2000 and 1000 e⁻; 4σ of the mean over 200 frames.
  EXPECT_NEAR(hot_sum / frames, 10 + 2000, 4 * std::sqrt(2000.0 / frames));
  EXPECT_NEAR(normal_sum / frames, 10 + 1000, 4 * std::sqrt(1000.0 / frames));
}

TEST_F(PixelDefects, MapsMustFitTheImageAndNeedASensor) {
  const NoiseOptions options =
      Options(std::string("{") + kSensor + R"(, "pixel_defects": {"dead_map": "dead.png"}})");
  try {
    ApplyNoise(cv::Mat::zeros(8, 8, CV_32FC1), options, 0);
    ADD_FAILURE() << "a 16x16 map on an 8x8 image was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pixel_defects.dead_map: a 16x16 map for a 8x8 image"),
              std::string::npos)
        << e.what();
  }
  try {
    Options(R"({"pixel_defects": {"dead_map": "dead.png"}})");
    ADD_FAILURE() << "pixel_defects without a sensor was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/pixel_defects");
  }
  try {
    Options(std::string("{") + kSensor + R"(, "pixel_defects": {"hot_map": "missing.tiff"}})");
    ADD_FAILURE() << "a missing map was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/pixel_defects/hot_map");
  }
}

}  // namespace
}  // namespace celestim
