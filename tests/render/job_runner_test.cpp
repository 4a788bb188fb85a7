// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/job_runner.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/image_io.h"
#include "render/radiometry.h"

namespace celestim {
namespace {

TEST(RunRenderJob, SensorWritesElectronsAndScalesThePngByTheFullWell) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_job_runner_sensor";
  std::filesystem::remove_all(dir);
  RenderJob job;
  job.scene.camera = CameraModel(48, 48, 200, 200, 24, 24);
  job.scene.sun.irradiance_W_m2 = 1000.0;
  job.scene.sensor = SensorDesc{0.02, 1e-6, 0.9, 0.6, 550.0, 2e6};  // ~1.1e6 e⁻ at the peak
  job.scene.outputs.radiance_tiff = true;
  job.scene.outputs.electrons_tiff = true;
  BodyDesc body;
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.sphere_frequency = 20;
  body.material = {"lambert", {{"albedo", 0.3}}};
  job.bodies = {body, body};  // the same shape twice: one mesh
  GeometrySample sample;
  sample.camera.position_m = {0, 0, -10};
  Pose left, right;
  left.position_m = {-1.2, 0, 0};
  right.position_m = {1.2, 0, 0};
  sample.bodies = {left, right};
  sample.sun.direction = Eigen::Vector3d(0, 0, -1);
  job.geometry.samples = {sample};
  const JobRunResult result = RunRenderJob(job, {dir.string(), false, 0, false});
  EXPECT_EQ(result.total_faces, 20u * 20 * 20);  // counted once
  ASSERT_EQ(result.samples.size(), 1u);
  const cv::Mat radiance = ReadImage((dir / "radiance/000000.tiff").string());
  const cv::Mat electrons = ReadImage((dir / "electrons/000000.tiff").string());
  const cv::Mat png = ReadImage((dir / "img/000000.png").string());
  const cv::Mat expected_electrons =
      ElectronsFromRadiance(radiance, job.scene.camera, *job.scene.sensor);
  EXPECT_EQ(cv::norm(electrons, expected_electrons, cv::NORM_INF), 0.0);
  double peak = 0;
  cv::Point at;
  cv::minMaxLoc(electrons, nullptr, &peak, nullptr, &at);
  ASSERT_GT(peak, 1000.0);
  EXPECT_LT(peak, 2e6);
  EXPECT_EQ(png.at<uint16_t>(at), static_cast<uint16_t>(std::lround(peak / 2e6 * 65535)));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace celestim
