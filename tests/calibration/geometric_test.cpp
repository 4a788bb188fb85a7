// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Geometric calibration against the synthetic optics' ground truth (the exact screen → camera
// mapping and camera model the bench JSON implies).
#include "calibration/geometric.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "tests/calibration/test_bench.h"

namespace celestim {
namespace {

using testing::TestBench;

struct MappingError {
  double rms_px = 0, max_px = 0;
  int count = 0;
};

// Dense screen → camera map against the truth over the field: screen pixels at least 4 px from
// the screen edge whose true image lies at least 2 px inside the camera.
MappingError DenseError(const GeometricCalibration& g, const SyntheticOptics& truth) {
  MappingError e;
  double sum = 0;
  const cv::Size screen = g.screen_to_camera_x.size();
  const CameraModel& cam = truth.camera();
  for (int r = 4; r < screen.height - 4; ++r) {
    for (int c = 4; c < screen.width - 4; ++c) {
      const Eigen::Vector2d s(c + 0.5, r + 0.5);
      const auto t = truth.ScreenToCamera(s);
      if (!t || t->x() < 2 || t->y() < 2 || t->x() > cam.width() - 2 || t->y() > cam.height() - 2) {
        continue;
      }
      const float ex = g.screen_to_camera_x.at<float>(r, c) - t->x();
      const float ey = g.screen_to_camera_y.at<float>(r, c) - t->y();
      const double d = std::hypot(ex, ey);
      if (!std::isfinite(d)) {
        e.max_px = 1e9;  // an unknown pixel inside the field counts as a failure
        continue;
      }
      sum += d * d;
      e.max_px = std::max(e.max_px, d);
      ++e.count;
    }
  }
  e.rms_px = std::sqrt(sum / std::max(1, e.count));
  return e;
}

MappingError ParametricError(const ParametricMapping& p, const SyntheticOptics& truth) {
  MappingError e;
  double sum = 0;
  const CameraModel& cam = truth.camera();
  for (int r = 4; r < truth.options().screen.height_px - 4; r += 2) {
    for (int c = 4; c < truth.options().screen.width_px - 4; c += 2) {
      const Eigen::Vector2d s(c + 0.5, r + 0.5);
      const auto t = truth.ScreenToCamera(s);
      const auto m = p.ScreenToCamera(s);
      if (!t || !m || t->x() < 2 || t->y() < 2 || t->x() > cam.width() - 2 ||
          t->y() > cam.height() - 2) {
        continue;
      }
      const double d = (*t - *m).norm();
      sum += d * d;
      e.max_px = std::max(e.max_px, d);
      ++e.count;
    }
  }
  e.rms_px = std::sqrt(sum / std::max(1, e.count));
  return e;
}

class GeometricCalibrationTest : public ::testing::Test {
 protected:
  static const GeometricCalibration& Result(bool noise) {
    return *testing::Calibrated(noise).calibration.geometric;
  }
};

TEST_F(GeometricCalibrationTest, NoiseFreeIntrinsicsMatchTheCamera) {
  const GeometricCalibration& g = Result(false);
  const CameraModel truth = TestBench(false).camera;
  std::printf(
      "intrinsics: fx %.3f (true %.3f), fy %.3f (%.3f), cx %.3f (%.3f), cy %.3f (%.3f), "
      "k1 %.5f (%.5f), rms %.4f px\n",
      g.camera.fx(),
      truth.fx(),
      g.camera.fy(),
      truth.fy(),
      g.camera.cx(),
      truth.cx(),
      g.camera.cy(),
      truth.cy(),
      g.camera.distortion().k1,
      truth.distortion().k1,
      g.intrinsics_rms_px);
  EXPECT_LT(std::abs(g.camera.fx() / truth.fx() - 1), 1e-3);
  EXPECT_LT(std::abs(g.camera.fy() / truth.fy() - 1), 1e-3);
  EXPECT_LT(std::abs(g.camera.cx() - truth.cx()), 0.2);
  EXPECT_LT(std::abs(g.camera.cy() - truth.cy()), 0.2);
  // The lens: k1 −0.08 recovered to 1e-4 (measured −0.07999), and the bench model's residual
  // over all views (measured 0.0018 px).
  EXPECT_NEAR(g.camera.distortion().k1, truth.distortion().k1, 1e-3);
  EXPECT_LT(g.intrinsics_rms_px, 0.01);
}

TEST_F(GeometricCalibrationTest, NoiseFreeDenseMappingMatchesTheTruth) {
  const GeometricCalibration& g = Result(false);
  SyntheticOptics truth(TestBench(false));
  const MappingError dense = DenseError(g, truth);
  const MappingError parametric = ParametricError(g.parametric, truth);
  std::printf(
      "noise-free: dense rms %.4f max %.4f px over %d screen px; parametric rms %.4f max "
      "%.4f px; corners: parametric rms %.4f max %.4f, dense rms %.4f max %.4f px\n",
      dense.rms_px,
      dense.max_px,
      dense.count,
      parametric.rms_px,
      parametric.max_px,
      g.parametric_residuals.rms_px,
      g.parametric_residuals.max_px,
      g.dense_residuals.rms_px,
      g.dense_residuals.max_px);
  EXPECT_GT(dense.count, 400000);
  EXPECT_LE(dense.rms_px, 0.05);
  EXPECT_LE(dense.max_px, 0.2);
  // The parametric model is the synthetic optics' own model: it must be exact (measured < 1e-4).
  EXPECT_GT(parametric.count, 100000);
  EXPECT_LE(parametric.rms_px, 1e-3);
  EXPECT_LE(parametric.max_px, 5e-3);
  // Against the home view's own samples and corners (detector-limited for the dense map).
  EXPECT_LE(g.parametric_residuals.rms_px, 0.01);
  EXPECT_LE(g.dense_residuals.rms_px, 0.2);
}

TEST_F(GeometricCalibrationTest, NoisyDenseMappingWithinAFifthOfAPixel) {
  const GeometricCalibration& g = Result(true);
  SyntheticOptics truth(TestBench(true));
  const MappingError dense = DenseError(g, truth);
  std::printf("EMVA 12-bit noise: dense rms %.4f max %.4f px; corners parametric rms %.4f px\n",
              dense.rms_px,
              dense.max_px,
              g.parametric_residuals.rms_px);
  EXPECT_LE(dense.rms_px, 0.2);
  // docs/calibration.md's targets with noise: max ≤ 0.2 px (measured 0.047), and the parametric
  // model still within a few hundredths of a pixel of the home view's samples (measured 0.014).
  EXPECT_LE(dense.max_px, 0.2);
  EXPECT_LE(g.parametric_residuals.rms_px, 0.05);
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

// A camera waiting for software triggers is triggered for each grab, so every averaged frame is
// exposed after the pattern was shown.
TEST(GrabAverage, TriggersASoftwareTriggeredCameraAfterEachShow) {
  testing::MockBench bench(testing::TestBench(false));
  CameraSettings settings;
  TriggerSettings trigger;
  trigger.mode = TriggerMode::kSoftware;
  settings.trigger = trigger;
  bench.camera.Configure(settings);
  const cv::Size screen = bench.display.size();
  const cv::Rect centre(256 - 32, 256 - 32, 64, 64);
  bench.display.Show(cv::Mat(screen, CV_8UC1, cv::Scalar(40)), 1);
  const double dim_dn = cv::mean(GrabAverage(bench.camera, 2, 0)(centre))[0];
  bench.display.Show(cv::Mat(screen, CV_8UC1, cv::Scalar(200)), 2);
  const double bright_dn = cv::mean(GrabAverage(bench.camera, 2, 0)(centre))[0];
  // Gamma 2.2: (200/40)^2.2 ≈ 34 times the luminance above the black level.
  EXPECT_GT(bright_dn, 10 * dim_dn);
}

}  // namespace
}  // namespace celestim
