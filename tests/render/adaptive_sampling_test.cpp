// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Adaptive sampling (render.error_target) against the analytic box-filtered image of a Lambert
// sphere (each pixel the mean of albedo·cos(i)/π·E over 16 × 16 points of the pixel, on the exact
// sphere): it must reach uniform 16 spp's error with far fewer rays, give the same image on any
// number of threads, and its Scene fields must refuse what they cannot mean.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/procedural_body.h"
#include "render/renderer.h"

namespace celestim {
namespace {

constexpr double kAlbedo = 0.3, kIrradiance = 1000.0, kDistance = 5.0;
constexpr int kSize = 128;
const double kFocalPx = 50.0 * std::sqrt(kDistance * kDistance - 1.0);  // limb at 50 px
const double kPhase = 60.0 * std::numbers::pi / 180.0;

SceneDesc SphereScene() {
  SceneDesc scene;
  scene.camera = CameraModel(kSize, kSize, kFocalPx, kFocalPx, kSize / 2.0, kSize / 2.0);
  scene.sun.irradiance_W_m2 = kIrradiance;
  return scene;
}

GeometrySample SphereSample() {
  GeometrySample sample;
  sample.camera.position_m = {0, 0, -kDistance};
  sample.bodies.push_back(Pose{});
  sample.sun.direction = Eigen::Vector3d(std::sin(kPhase), 0, -std::cos(kPhase));
  return sample;
}

std::unique_ptr<Renderer> SphereRenderer(int threads) {
  auto renderer = std::make_unique<Renderer>(threads);
  static const auto mesh = std::make_shared<const TriangleMesh>(MakeGeodesicSphere(120));
  BodyDesc body;
  body.material.parameters = {{"albedo", kAlbedo}};
  body.shape.smooth_normals = true;
  renderer->AddBody(mesh, body);
  return renderer;
}

// The pixel means of the exact sphere's Lambert radiance (16 × 16 points per pixel).
cv::Mat AnalyticImage() {
  const SceneDesc scene = SphereScene();
  const Eigen::Vector3d origin(0, 0, -kDistance);
  const Eigen::Vector3d sun = SphereSample().sun.direction->normalized();
  cv::Mat image(kSize, kSize, CV_64FC1);
  for (int row = 0; row < kSize; ++row) {
    for (int col = 0; col < kSize; ++col) {
      double sum = 0;
      for (int j = 0; j < 16; ++j) {
        for (int i = 0; i < 16; ++i) {
          const Eigen::Vector3d dir =
              scene.camera.Unproject({col + (i + 0.5) / 16, row + (j + 0.5) / 16});
          const double b = origin.dot(dir), c = origin.squaredNorm() - 1.0;
          if (b * b - c < 0) continue;
          const Eigen::Vector3d normal = origin + (-b - std::sqrt(b * b - c)) * dir;
          sum += std::max(0.0, normal.dot(sun)) * kAlbedo / std::numbers::pi * kIrradiance;
        }
      }
      image.at<double>(row, col) = sum / 256.0;
    }
  }
  return image;
}

double Rmse(const cv::Mat& rendered, const cv::Mat& truth) {
  cv::Mat as_double;
  rendered.convertTo(as_double, CV_64F);
  const cv::Mat difference = as_double - truth;
  return std::sqrt(cv::mean(difference.mul(difference))[0]);
}

TEST(AdaptiveSampling, ReachesUniform16ErrorWithAFractionOfTheRays) {
  const cv::Mat truth = AnalyticImage();
  const auto renderer = SphereRenderer(2);
  SceneDesc uniform = SphereScene();
  uniform.render.samples_per_pixel = 16;
  const RenderedFrame sixteen = renderer->Render(uniform, SphereSample());
  SceneDesc adaptive = SphereScene();
  adaptive.render.error_target = ErrorTargetDesc{};
  adaptive.render.error_target->relative = 0.2;
  const RenderedFrame frame = renderer->Render(adaptive, SphereSample());
  const double error_16 = Rmse(sixteen.radiance, truth),
               error_adaptive = Rmse(frame.radiance, truth);
  std::printf(
      "RMSE uniform 16: %.4g (%zu primary rays), adaptive: %.4g (%zu primary rays, %zu refined)\n",
      error_16,
      sixteen.stats.primary_rays,
      error_adaptive,
      frame.stats.primary_rays,
      frame.stats.refined_pixels);
  EXPECT_LE(error_adaptive, error_16);
  EXPECT_LT(frame.stats.primary_rays, sixteen.stats.primary_rays / 3);
  EXPECT_GT(frame.stats.refined_pixels, 0u);
  // The refined pixels are the limb and the terminator: a small share of the disk.
  EXPECT_LT(frame.stats.refined_pixels, frame.stats.hit_pixels / 3);
  // A tighter target costs more rays and errs less.
  SceneDesc tight = adaptive;
  tight.render.error_target->relative = 0.02;
  const RenderedFrame tighter = renderer->Render(tight, SphereSample());
  EXPECT_GT(tighter.stats.primary_rays, frame.stats.primary_rays);
  EXPECT_LT(Rmse(tighter.radiance, truth), error_adaptive);
}

TEST(AdaptiveSampling, TheImageDoesNotDependOnTheThreadCount) {
  SceneDesc scene = SphereScene();
  scene.render.error_target = ErrorTargetDesc{};
  scene.sun.extended_disk = true;  // random shadow rays too
  const RenderedFrame one = SphereRenderer(1)->Render(scene, SphereSample());
  const RenderedFrame two = SphereRenderer(2)->Render(scene, SphereSample());
  EXPECT_EQ(cv::norm(one.radiance, two.radiance, cv::NORM_INF), 0.0);
  EXPECT_EQ(one.stats.primary_rays, two.stats.primary_rays);
}

TEST(AdaptiveSampling, SceneFieldsAreCheckedAndRoundTrip) {
  const nlohmann::json camera = {{"resolution_px", {32, 32}}, {"fov_deg", 10}};
  const SceneDesc scene = ReadScene(
      {{"camera", camera},
       {"render",
        {{"error_target",
          {{"relative", 0.005}, {"confidence", 0.99}, {"max_samples_per_pixel", 1024}}}}}},
      "s.json");
  ASSERT_TRUE(scene.render.error_target);
  EXPECT_NEAR(scene.render.error_target->z, 2.5758293035489, 1e-9);
  const SceneDesc again = ReadScene(SceneToJson(scene), "s.json");
  ASSERT_TRUE(again.render.error_target);
  EXPECT_EQ(again.render.error_target->max_samples_per_pixel, 1024);
  EXPECT_DOUBLE_EQ(again.render.error_target->relative, 0.005);
  EXPECT_THROW(
      ReadScene({{"camera", camera},
                 {"render", {{"samples_per_pixel", 16}, {"error_target", {{"relative", 0.01}}}}}},
                "s.json"),
      ConfigError);
  EXPECT_THROW(ReadScene({{"camera", camera},
                          {"render", {{"error_target", {{"max_samples_per_pixel", 100}}}}}},
                         "s.json"),
               ConfigError);
  EXPECT_THROW(
      ReadScene({{"camera", camera}, {"render", {{"error_target", {{"relative", 0}}}}}}, "s.json"),
      ConfigError);
}

}  // namespace
}  // namespace celestim
