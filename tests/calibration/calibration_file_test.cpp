// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "calibration/calibration_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "calibration/prewarp.h"
#include "core/errors.h"
#include "tests/calibration/test_bench.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

class CalibrationFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs the tests of this suite in parallel processes.
    dir_ = fs::temp_directory_path() /
           ("celestim_calibration_file_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CalibrationFileTest, RoundTripsEveryPart) {
  Calibration c = testing::Calibrated(false).calibration;
  c.geometric_date_utc = c.photometric_date_utc = UtcNow();
  SaveCalibration(dir_.string(), c);
  for (const char* name : {"calibration.json",
                           "screen_to_camera_x.tiff",
                           "camera_to_screen_y.tiff",
                           "black_dn.tiff",
                           "flat.tiff"}) {
    EXPECT_TRUE(fs::exists(dir_ / name)) << name;
  }
  const Calibration back = LoadCalibrationFor(dir_.string(), c.devices, true);
  const GeometricCalibration& g = *c.geometric;
  const GeometricCalibration& h = *back.geometric;
  EXPECT_EQ(back.geometric_date_utc, c.geometric_date_utc);
  EXPECT_DOUBLE_EQ(h.camera.fx(), g.camera.fx());
  EXPECT_DOUBLE_EQ(h.camera.distortion().k1, g.camera.distortion().k1);
  EXPECT_DOUBLE_EQ(h.parametric_residuals.rms_px, g.parametric_residuals.rms_px);
  // NaN where unknown in both; equal elsewhere.
  cv::Mat diff;
  cv::absdiff(h.screen_to_camera_x, g.screen_to_camera_x, diff);
  cv::patchNaNs(diff, 0);
  EXPECT_EQ(cv::norm(diff, cv::NORM_INF), 0);
  const Eigen::Vector2d s(360.5, 300.5);
  EXPECT_NEAR((*h.parametric.ScreenToCamera(s) - *g.parametric.ScreenToCamera(s)).norm(), 0, 1e-9);
  EXPECT_EQ(back.photometric->lut.levels, c.photometric->lut.levels);
  EXPECT_DOUBLE_EQ(back.photometric->dn_per_level, c.photometric->dn_per_level);
  EXPECT_EQ(cv::norm(back.photometric->flat, c.photometric->flat, cv::NORM_INF), 0);
}

TEST_F(CalibrationFileTest, RefusesOtherDevicesAndResolutions) {
  const Calibration c = testing::Calibrated(false).calibration;
  SaveCalibration(dir_.string(), c);
  BenchDevices other = c.devices;
  other.camera_id = "aravis:127.0.0.2";
  try {
    LoadCalibrationFor(dir_.string(), other, false);
    ADD_FAILURE() << "a calibration for another camera was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("made for camera 'mock:mock-0001'"), std::string::npos)
        << e.what();
  }
  other = c.devices;
  other.screen_size = {1440, 1440};
  EXPECT_THROW(LoadCalibrationFor(dir_.string(), other, false), InputError);
  other = c.devices;
  other.camera_size = {256, 256};
  try {
    LoadCalibrationFor(dir_.string(), other, false);
    ADD_FAILURE() << "a calibration for another resolution was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("512x512"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("256x256"), std::string::npos) << e.what();
  }
}

TEST_F(CalibrationFileTest, NamesTheBadField) {
  fs::create_directories(dir_);
  std::ofstream(dir_ / "calibration.json")
      << R"({"format": "celestim-calibration-1", "display": {"id": "d", "width_px": 64,
      "height_px": 64, "bit_depth": 8}, "camera": {"id": "c", "width_px": 32, "height_px": "x"}})";
  try {
    LoadCalibration(dir_.string());
    ADD_FAILURE() << "accepted a bad file";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/camera/height_px");
  }
  EXPECT_THROW(LoadCalibration((dir_ / "missing").string()), InputError);
}

}  // namespace
}  // namespace celestim
