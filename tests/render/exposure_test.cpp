// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Exposure timing against analytic truths: a rolling shutter's skew of a body seen by a turning
// camera (column = cx − f·tan(ω t_row)), a global shutter's motion streak (its variance grows by
// L²/12 with L = f·ω·T), frame-transfer smear (frame_transfer / exposure × the column mean), a
// still scene unchanged by an exposure block, and the Scene and Geometry fields.

#include "render/exposure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/procedural_body.h"
#include "core/record_json.h"
#include "render/renderer.h"

namespace celestim {
namespace {

constexpr double kRange_m = 100.0;

SceneDesc Scene(int size, int samples_per_pixel) {
  SceneDesc scene;
  scene.camera = CameraModel::FromFieldOfView(size, size, 10.0 * std::numbers::pi / 180.0);
  scene.render.samples_per_pixel = samples_per_pixel;
  scene.image.radiance_full_scale_W_m2_sr = 100.0;
  return scene;
}

// A unit sphere 100 m ahead of the camera, lit from behind the camera (zero phase at t = 0).
GeometrySample Sample(double camera_rate_rad_s) {
  GeometrySample sample;
  sample.camera.angular_velocity_rad_s = Eigen::Vector3d(0, camera_rate_rad_s, 0);
  Pose body;
  body.position_m = Eigen::Vector3d(0, 0, kRange_m);
  sample.bodies.push_back(body);
  sample.sun.direction = Eigen::Vector3d(0, 0, -1);
  return sample;
}

Renderer& SphereRenderer() {
  static Renderer* renderer = [] {
    auto* r = new Renderer(2);
    ReflectanceDesc lambert;
    r->AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(60, 1.0)), lambert, 1);
    return r;
  }();
  return *renderer;
}

// Radiance-weighted mean column of a row, and the row's total.
std::pair<double, double> RowCentroid(const cv::Mat& radiance, int row) {
  double total = 0, moment = 0;
  for (int c = 0; c < radiance.cols; ++c) {
    const double v = radiance.at<float>(row, c);
    total += v;
    moment += v * (c + 0.5);
  }
  return {total > 0 ? moment / total : 0.0, total};
}

// Variance along x of the frame's radiance.
double VarianceX(const cv::Mat& radiance) {
  double total = 0, mean = 0, second = 0;
  for (int r = 0; r < radiance.rows; ++r) {
    for (int c = 0; c < radiance.cols; ++c) {
      const double v = radiance.at<float>(r, c), x = c + 0.5;
      total += v;
      mean += v * x;
      second += v * x * x;
    }
  }
  mean /= total;
  return second / total - mean * mean;
}

TEST(Exposure, RollingShutterSkewsABodyAsTheCameraTurns) {
  SceneDesc scene = Scene(128, 16);
  ExposureDesc exposure;
  exposure.duration_s = 1e-5;
  exposure.rolling_shutter = true;
  exposure.row_time_s = 1e-4;
  exposure.max_step_px = 0.05;
  scene.exposure = exposure;
  const double omega_rad_s = 4.0;
  const RenderedFrame frame = SphereRenderer().Render(scene, Sample(omega_rad_s));
  // Row r's window is centred at (r − 63.5) · row_time: the camera has turned by ω t about +Y,
  // which moves a point ahead to x = cx − f · tan(ω t).
  int rows_checked = 0;
  double worst_px = 0;
  for (int r = 0; r < 128; ++r) {
    const auto [centroid, total] = RowCentroid(frame.radiance, r);
    if (total < 0.3 * RowCentroid(frame.radiance, 64).second) continue;  // chord too short
    const double t_s = (r - 63.5) * exposure.row_time_s;
    const double expected = scene.camera.cx() - scene.camera.fx() * std::tan(omega_rad_s * t_s);
    worst_px = std::max(worst_px, std::abs(centroid - expected));
    ++rows_checked;
  }
  EXPECT_GE(rows_checked, 10);
  EXPECT_LT(worst_px, 0.1);
  // The skew is real: from the body's top row to its bottom it spans several pixels.
  EXPECT_GT(scene.camera.fx() * omega_rad_s * exposure.row_time_s * rows_checked, 3.0);
}

TEST(Exposure, GlobalShutterStreakLengthIsRateTimesExposure) {
  SceneDesc scene = Scene(160, 4);
  const RenderedFrame still = SphereRenderer().Render(scene, Sample(0));
  ExposureDesc exposure;
  exposure.duration_s = 0.01;
  scene.exposure = exposure;
  const double omega_rad_s = 2.0;  // 0.02 rad over the exposure
  const RenderedFrame moving = SphereRenderer().Render(scene, Sample(omega_rad_s));
  const double expected_px = scene.camera.fx() * omega_rad_s * exposure.duration_s;
  // Variances add under the convolution with a uniform streak of length L: L² / 12.
  const double measured_px =
      std::sqrt(12.0 * (VarianceX(moving.radiance) - VarianceX(still.radiance)));
  EXPECT_NEAR(measured_px, expected_px, 0.1) << "expected " << expected_px << " px";
  EXPECT_GT(expected_px, 10.0);
  // The flux is the still frame's: a streak spreads the light, it adds none.
  EXPECT_NEAR(cv::sum(moving.radiance)[0] / cv::sum(still.radiance)[0], 1.0, 2e-3);
}

TEST(Exposure, FrameTransferSmearIsReadoutOverExposureTimesTheColumnMean) {
  SceneDesc scene = Scene(96, 1);
  const RenderedFrame clean = SphereRenderer().Render(scene, Sample(0));
  ExposureDesc exposure;
  exposure.duration_s = 0.02;
  exposure.frame_transfer_s = 0.002;
  scene.exposure = exposure;
  const RenderedFrame smeared = SphereRenderer().Render(scene, Sample(0));
  cv::Mat column_mean;
  cv::reduce(clean.radiance, column_mean, 0, cv::REDUCE_AVG, CV_64F);
  int streaked_columns = 0;
  for (int c = 0; c < 96; ++c) {
    const double mean = column_mean.at<double>(0, c);
    if (mean <= 0) continue;
    ++streaked_columns;
    // Above and below the body: the streak alone.
    const double streak = smeared.radiance.at<float>(2, c) - clean.radiance.at<float>(2, c);
    EXPECT_NEAR(streak / mean, 0.1, 1e-3) << "column " << c;
  }
  EXPECT_GT(streaked_columns, 5);
}

TEST(Exposure, AStillSceneIsTheInstantWhateverTheShutter) {
  SceneDesc scene = Scene(64, 4);
  const RenderedFrame instant = SphereRenderer().Render(scene, Sample(0));
  ExposureDesc exposure;
  exposure.duration_s = 0.5;
  exposure.rolling_shutter = true;
  exposure.row_time_s = 1e-3;
  scene.exposure = exposure;
  EXPECT_FALSE(NeedsTimeIntegration(scene, Sample(0)));
  const RenderedFrame timed = SphereRenderer().Render(scene, Sample(0));
  EXPECT_EQ(cv::norm(instant.radiance, timed.radiance, cv::NORM_INF), 0.0);
}

TEST(Exposure, TimeSamplesBoundTheMotionBetweenThemAndAreOdd) {
  ExposureDesc exposure;
  exposure.duration_s = 0.01;
  exposure.max_step_px = 0.25;
  EXPECT_EQ(TimeSamplesPerWindow(exposure, 0.0), 1);
  EXPECT_EQ(TimeSamplesPerWindow(exposure, 100.0), 5);    // 1 px: 4 steps, made odd
  EXPECT_EQ(TimeSamplesPerWindow(exposure, 1000.0), 41);  // 10 px
  exposure.max_time_samples = 16;
  EXPECT_EQ(TimeSamplesPerWindow(exposure, 1e6), 15);
}

TEST(Exposure, PosesMoveAtTheirRates) {
  Pose pose;
  pose.position_m = Eigen::Vector3d(1, 2, 3);
  pose.velocity_m_s = Eigen::Vector3d(0.5, 0, -1);
  pose.angular_velocity_rad_s = Eigen::Vector3d(0, 0, std::numbers::pi / 2);  // 90°/s about Z
  const Pose later = pose.At(1.0);
  EXPECT_TRUE(later.position_m.isApprox(Eigen::Vector3d(1.5, 2, 2)));
  // The frame's x axis turned from inertial +X to +Y.
  EXPECT_TRUE(
      (later.orientation * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  const Pose back = ReadPoseJson(JsonReader(PoseToJson(later), "pose.json"));
  EXPECT_TRUE(back.angular_velocity_rad_s.isApprox(pose.angular_velocity_rad_s, 1e-15));
  EXPECT_TRUE(back.velocity_m_s.isApprox(pose.velocity_m_s));
  // A still pose writes no rates.
  EXPECT_FALSE(PoseToJson(Pose{}).contains("velocity_m_s"));
}

TEST(Exposure, SceneBlockIsReadCheckedAndWrittenBack) {
  const nlohmann::json json = nlohmann::json::parse(R"({
    "camera": {"resolution_px": [64, 48], "fov_deg": 20},
    "exposure": {"duration_s": 0.01, "shutter": "rolling", "row_time_s": 2e-5,
                 "frame_transfer_s": 1e-3}})");
  const SceneDesc scene = ReadScene(json, "scene.json");
  ASSERT_TRUE(scene.exposure);
  EXPECT_TRUE(scene.exposure->rolling_shutter);
  EXPECT_DOUBLE_EQ(scene.exposure->row_time_s, 2e-5);
  const SceneDesc back = ReadScene(SceneToJson(scene), "back.json");
  EXPECT_DOUBLE_EQ(back.exposure->frame_transfer_s, 1e-3);
  auto message = [](const std::string& text) {
    try {
      ReadScene(nlohmann::json::parse(text), "scene.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(R"({"camera": {"resolution_px": [8, 8], "fov_deg": 20},
                        "exposure": {"duration_s": 0.01, "shutter": "rolling"}})")
                .find("scene.json: /exposure: a rolling shutter needs row_time_s"),
            std::string::npos);
  EXPECT_NE(message(R"({"camera": {"resolution_px": [8, 8], "fov_deg": 20},
                        "exposure": {"shutter": "global"}})")
                .find("needs duration_s"),
            std::string::npos);
  EXPECT_NE(message(R"({"camera": {"resolution_px": [8, 8], "fov_deg": 20},
                        "sensor": {"aperture_diameter_m": 0.02, "exposure_s": 0.02},
                        "exposure": {"duration_s": 0.01}})")
                .find("/exposure/duration_s"),
            std::string::npos);
}

}  // namespace
}  // namespace celestim
