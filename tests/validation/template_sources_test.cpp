// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "validation/template_sources.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "tests/support/generated_body.h"

namespace celestim {
namespace {

TEST(TemplateSources, SweepRendersEveryCombinationOnDemand) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_sweep_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "sweep.json")
      << R"({"models": [{"model": "lambert"}, {"model": "hapke", "b": -0.3}],
                                           "albedo": [0.1, 0.2], "irradiance_W_m2": [1000]})";
  const TemplateSweep sweep = ReadTemplateSweep((dir / "sweep.json").string());
  RenderJob job;
  job.scene.camera = CameraModel(48, 48, 150, 150, 24, 24);
  BodyDesc body;
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.sphere_frequency = 10;
  job.bodies = {body};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {0, 0, -6};
  sample.sun.direction = Eigen::Vector3d(0.3, 0, -1).normalized();
  job.geometry.samples = {sample};
  const auto templates = TemplatesFromSweep(job, sweep);
  ASSERT_EQ(templates.size(), 4u);
  EXPECT_EQ(templates[0].id, "lambert_albedo0.1_E1000");
  EXPECT_EQ(templates[3].id, "hapke_albedo0.2_E1000");
  const cv::Mat a = templates[0].load(), b = templates[1].load();
  // Lambert at twice the albedo: twice the values (below saturation).
  double peak_a = 0, peak_b = 0;
  cv::minMaxLoc(a, nullptr, &peak_a);
  cv::minMaxLoc(b, nullptr, &peak_b);
  EXPECT_NEAR(peak_b / peak_a, 2.0, 1e-5);
  EXPECT_GT(cv::norm(templates[2].load(), templates[3].load(), cv::NORM_INF), 0.0);
  std::ofstream(dir / "bad.json")
      << R"({"models": [{"model": "phong"}], "albedo": [0.1], "irradiance_W_m2": [1]})";
  EXPECT_THROW(ReadTemplateSweep((dir / "bad.json").string()), ConfigError);
  EXPECT_THROW(TemplatesFromFiles((dir / "*.nothing").string()), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

TEST(TemplateSources, SweepOfAGeneratedBodyKeepsItsBoulders) {
  const RenderJob job = testing::GeneratedBodyJob(96, {});
  TemplateSweep sweep;
  sweep.models = {ReflectanceDesc{}};
  sweep.albedos = {0.2};
  sweep.irradiances_W_m2 = {1361.0};
  const auto templates = TemplatesFromSweep(job, sweep);
  ASSERT_EQ(templates.size(), 1u);
  const double full_scale = job.scene.RadianceFullScale();
  const cv::Mat expected = cv::min(testing::DirectRadiance(job, true) / full_scale, 1.0);
  const cv::Mat bare = cv::min(testing::DirectRadiance(job, false) / full_scale, 1.0);
  const cv::Mat got = templates[0].load();
  EXPECT_LT(cv::norm(got, expected, cv::NORM_INF), 1e-6);
  EXPECT_GT(testing::DifferingPixels(got, bare, 0.02), 50);
}

}  // namespace
}  // namespace celestim
