// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mocks/mock_camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"

namespace celestim {
namespace {

SyntheticOpticsOptions SmallBench(bool noise) {
  SyntheticOpticsOptions o;
  o.screen.width_px = 360;
  o.screen.height_px = 360;
  o.screen.pixel_pitch_um = 176.4;
  o.screen.presentation.background_level = 1.0;  // a white screen before any frame
  o.pixel_size_um = 72;
  o.camera = CameraModel::FromFocalLength(256, 256, 50.7e-3, 72e-6);
  o.collimator.vignetting_cos_power = 0;
  o.sensor.input_unit = EmvaSensorOptions::InputUnit::kPhotons;
  o.sensor.quantum_efficiency = 0.5;
  o.sensor.gain_dn_per_e = 0.05;
  o.sensor.full_well_e = 60000;
  o.sensor.dark_offset_dn = 20;
  o.sensor.exposure_s = 1e-4;
  o.noise = noise;
  return o;
}

TEST(MockCamera, GrabsTheMeanSignalWithoutNoise) {
  const SyntheticOpticsOptions o = SmallBench(false);
  const MockDisplay display(o.screen);
  MockCamera camera(display, o);
  camera.Start();
  const Frame frame = camera.Grab(1.0);
  ASSERT_EQ(frame.status, GrabStatus::kComplete);
  ASSERT_EQ(frame.image.type(), CV_16UC1);
  EXPECT_EQ(frame.frame_id, 1u);
  // DN = round(offset + K · η · photons), photons = L · photons per radiance.
  const double photons = display.PixelRadiance(255) * camera.optics().PhotonsPerRadiance(1e-4);
  const double expected = std::round(20 + 0.05 * 0.5 * photons);
  EXPECT_EQ(frame.image.at<std::uint16_t>(128, 128), expected);
  // 6 dB of gain doubles K; the black level moves the offset.
  CameraSettings s;
  s.gain = 20 * std::log10(2.0);
  s.black_level = 100;
  camera.Configure(s);
  EXPECT_EQ(camera.Grab(1.0).image.at<std::uint16_t>(128, 128),
            std::round(100 + 2 * 0.05 * 0.5 * photons));
}

TEST(MockCamera, NoisyFramesVaryAroundTheMean) {
  const SyntheticOpticsOptions o = SmallBench(true);
  const MockDisplay display(o.screen);
  MockCamera camera(display, o);
  camera.Start();
  const cv::Mat a = camera.Grab(1.0).image, b = camera.Grab(1.0).image;
  EXPECT_GT(cv::norm(a, b, cv::NORM_L1), 0);
  const cv::Rect centre(96, 96, 64, 64);
  const double photons = display.PixelRadiance(255) * camera.optics().PhotonsPerRadiance(1e-4);
  const double mean_dn = 20 + 0.05 * 0.5 * photons;
  EXPECT_NEAR(cv::mean(a(centre))[0], mean_dn, 0.5);
  // Shot noise: σ² ≈ K² (σ_d² + η·photons) + 1/12 over the flat centre.
  cv::Scalar mean, stddev;
  cv::meanStdDev(a(centre), mean, stddev);
  const double expected_var = 0.05 * 0.05 * (25 + 0.5 * photons) + 1.0 / 12;
  EXPECT_NEAR(stddev[0] * stddev[0] / expected_var, 1.0, 0.15);
}

TEST(MockCamera, AppliesAndRefusesSettings) {
  const SyntheticOpticsOptions o = SmallBench(false);
  const MockDisplay display(o.screen);
  MockCamera camera(display, o);
  EXPECT_EQ(camera.info().backend, "mock");
  EXPECT_EQ(camera.Grab(0.1).status, GrabStatus::kTimeout);  // not streaming
  CameraSettings s;
  s.roi = cv::Rect(11, 21, 101, 64);
  s.pixel_format = PixelFormat::kMono8;
  const AppliedCameraSettings applied = camera.Configure(s);
  EXPECT_EQ(applied.roi, cv::Rect(10, 20, 100, 64));  // increments of 2
  camera.Start();
  const Frame frame = camera.Grab(1.0);
  EXPECT_EQ(frame.image.size(), cv::Size(100, 64));
  EXPECT_EQ(frame.image.type(), CV_8UC1);
  CameraSettings bad;
  bad.exposure_s = 20;
  try {
    camera.Configure(bad);
    ADD_FAILURE() << "an exposure of 20 s was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("[1e-05, 10] s"), std::string::npos) << e.what();
  }
  EXPECT_EQ(camera.applied().roi, applied.roi);  // nothing applied
  bad = {};
  bad.roi = cv::Rect(200, 0, 100, 100);
  EXPECT_THROW(camera.Configure(bad), InputError);
  // Software trigger: one frame per trigger.
  CameraSettings trigger;
  trigger.trigger = TriggerSettings{TriggerMode::kSoftware};
  camera.Configure(trigger);
  EXPECT_EQ(camera.Grab(0.1).status, GrabStatus::kTimeout);
  camera.SoftwareTrigger();
  EXPECT_EQ(camera.Grab(0.1).status, GrabStatus::kComplete);
  EXPECT_EQ(camera.Grab(0.1).status, GrabStatus::kTimeout);
  EXPECT_EQ(camera.statistics().completed, 2u);
}

}  // namespace
}  // namespace celestim
