// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "validation/template_sources.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "core/render_job.h"
#include "render/renderer.h"
#include "tests/support/generated_body.h"

namespace celestim {
namespace {

// A faceted sphere of radius 1 m, 6 m in front of a `size_px`² camera, lit from `sun`.
RenderJob SmallSphereJob(int size_px = 64,
                         double focal_px = 180,
                         int frequency = 12,
                         const Eigen::Vector3d& sun = Eigen::Vector3d(0.6, 0.2, -1)) {
  RenderJob job;
  job.scene.camera = CameraModel(size_px, size_px, focal_px, focal_px, size_px / 2, size_px / 2);
  BodyDesc body;
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.sphere_frequency = frequency;
  job.bodies = {body};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {0, 0, -6};
  sample.sun.direction = sun.normalized();
  job.geometry.samples = {sample};
  return job;
}

TEST(TemplateSources, SweepRendersEveryCombinationOnDemand) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_sweep_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "sweep.json")
      << R"({"models": [{"model": "lambert"}, {"model": "hapke", "b": -0.3}],
                                           "albedo": [0.1, 0.2], "irradiance_W_m2": [1000]})";
  const TemplateSweep sweep = ReadTemplateSweep((dir / "sweep.json").string());
  const RenderJob job = SmallSphereJob(48, 150, 10, Eigen::Vector3d(0.3, 0, -1));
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

TEST(PoseJitter, PoseZeroIsNominalAndJitterStaysWithinItsBounds) {
  const RenderJob job = SmallSphereJob();
  PoseJitter jitter;
  jitter.count = 50;
  jitter.attitude_rad = 0.02;
  jitter.range_fraction = 0.05;
  const auto& nominal = job.geometry.samples;
  const auto same = JitteredSamples(nominal, jitter, 0);
  EXPECT_EQ(same[0].camera.position_m, nominal[0].camera.position_m);
  EXPECT_EQ(same[0].bodies[0].orientation.coeffs(), nominal[0].bodies[0].orientation.coeffs());
  double largest_angle = 0, largest_range = 0;
  for (int k = 1; k <= jitter.count; ++k) {
    const auto moved = JitteredSamples(nominal, jitter, k);
    const double angle =
        moved[0].bodies[0].orientation.angularDistance(nominal[0].bodies[0].orientation);
    const double range = moved[0].camera.position_m.norm() / nominal[0].camera.position_m.norm();
    EXPECT_LE(angle, jitter.attitude_rad + 1e-12);
    EXPECT_LE(std::abs(range - 1), jitter.range_fraction + 1e-12);
    // The camera moves along the line to the body only: its direction is unchanged.
    EXPECT_LT((moved[0].camera.position_m.normalized() - nominal[0].camera.position_m.normalized())
                  .norm(),
              1e-15);
    EXPECT_NEAR(angle, std::abs(JitterOffset(jitter, k).rotation.angle()), 1e-9);
    largest_angle = std::max(largest_angle, angle);
    largest_range = std::max(largest_range, std::abs(range - 1));
    // Deterministic for the seed.
    EXPECT_EQ(JitteredSamples(nominal, jitter, k)[0].camera.position_m, moved[0].camera.position_m);
  }
  // Uniform in ±bound: 50 draws come near it.
  EXPECT_GT(largest_angle, 0.8 * jitter.attitude_rad);
  EXPECT_GT(largest_range, 0.8 * jitter.range_fraction);
  EXPECT_THROW(JitteredSamples(nominal, jitter, 51), InputError);
  jitter.range_fraction = 1.5;
  EXPECT_THROW(jitter.Check(), InputError);
}

TEST(TemplateSources, SweepFileReadsPoseJitterInDegrees) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_sweep_jitter_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "sweep.json") << R"({"models": [{"model": "lambert"}], "albedo": [0.1],
      "irradiance_W_m2": [1000],
      "pose_jitter": {"count": 3, "attitude_deg": 0.5, "range_fraction": 0.01, "seed": 7}})";
  const TemplateSweep sweep = ReadTemplateSweep((dir / "sweep.json").string());
  EXPECT_EQ(sweep.pose_jitter.count, 3);
  EXPECT_NEAR(sweep.pose_jitter.attitude_rad, 0.5 * 3.14159265358979323846 / 180, 1e-15);
  EXPECT_EQ(sweep.pose_jitter.seed, 7u);
  const auto templates = TemplatesFromSweep(SmallSphereJob(), sweep);
  ASSERT_EQ(templates.size(), 4u);
  EXPECT_EQ(templates[0].id, "lambert_albedo0.1_E1000_pose0");
  EXPECT_EQ(templates[3].id, "lambert_albedo0.1_E1000_pose3");
  std::ofstream(dir / "bad.json") << R"({"models": [{"model": "lambert"}], "albedo": [0.1],
      "irradiance_W_m2": [1000], "pose_jitter": {"count": 2.5}})";
  try {
    ReadTemplateSweep((dir / "bad.json").string());
    ADD_FAILURE() << "a fractional count was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("count"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(TemplateSources, InterReflectionsOrStarsMakeEveryAlbedoARender) {
  RenderJob job = SmallSphereJob();
  const ReflectanceDesc lambert{"lambert", {{"albedo", 0.1}}};
  EXPECT_TRUE(IsLinearInAlbedo(lambert, job.scene));
  EXPECT_FALSE(IsLinearInAlbedo(ReflectanceDesc{"hapke", {{"w", 0.1}}}, job.scene));
  EXPECT_EQ(SweepRenders(job, {lambert}, PoseJitter{}, 1).NumRenders({0.1, 0.2, 0.3}), 1u);
  job.scene.render.bounces = 1;
  EXPECT_FALSE(IsLinearInAlbedo(lambert, job.scene));
  EXPECT_EQ(SweepRenders(job, {lambert}, PoseJitter{}, 1).NumRenders({0.1, 0.2, 0.3}), 3u);
}

// The sweep's shortcut (one render per model and pose, scaled; rendered on demand in parallel)
// ranks the templates exactly as rendering every template does.
TEST(TemplateSources, ScaledSweepRanksTemplatesAsRenderingEachOneDoes) {
  const RenderJob job = SmallSphereJob();
  TemplateSweep sweep;
  sweep.models = {ReflectanceDesc{"lambert", {{"albedo", 0.1}}},
                  ReflectanceDesc{"minnaert", {{"albedo", 0.1}, {"k0", 0.7}}}};
  sweep.albedos = {0.08, 0.12, 0.2};
  sweep.irradiances_W_m2 = {900, 1361};
  sweep.pose_jitter.count = 2;
  sweep.pose_jitter.attitude_rad = 0.05;
  sweep.pose_jitter.range_fraction = 0.03;
  const std::vector<TemplateSource> scaled = TemplatesFromSweep(job, sweep);
  ASSERT_EQ(scaled.size(), 36u);

  // The reference: each template rendered on its own, in the sweep's order.
  std::vector<cv::Mat> direct_images;
  for (const ReflectanceDesc& model : sweep.models) {
    for (int pose = 0; pose < sweep.pose_jitter.NumPoses(); ++pose) {
      for (double albedo : sweep.albedos) {
        for (double irradiance : sweep.irradiances_W_m2) {
          Renderer renderer(1);
          BodyDesc body = job.bodies[0];
          body.material = WithAlbedo(model, albedo);
          renderer.AddBody(BuildBodyMesh(body), body);
          SceneDesc scene = job.scene;
          scene.sun.irradiance_W_m2 = irradiance;
          const cv::Mat radiance =
              renderer
                  .Render(scene, JitteredSamples(job.geometry.samples, sweep.pose_jitter, pose)[0])
                  .radiance;
          direct_images.push_back(
              cv::min(cv::max(radiance / job.scene.RadianceFullScale(), 0.0), 1.0));
        }
      }
    }
  }
  std::vector<TemplateSource> direct;
  for (std::size_t i = 0; i < direct_images.size(); ++i) {
    const cv::Mat image = direct_images[i];
    direct.push_back({scaled[i].id, [image] { return image; }});
  }
  // The "real" frame: the minnaert template of pose 1 at 0.12 and 1361 W/m², brighter by 5 %.
  const cv::Mat real = direct_images[18 + 6 + 3] * 1.05;
  ValidationOptions options;
  options.top_m = 6;
  options.top_l = 4;
  options.gaussian_means = {0.01, 0.05};
  options.gaussian_variances = {1e-5, 1e-4};
  options.blur_sigmas_px = {0.6, 1.0};
  options.brightness_gains = {1.0, 1.1};
  const ValidationReport a = RunValidation(real, scaled, options);
  const ValidationReport b = RunValidation(real, direct, options);
  ASSERT_EQ(a.templates.size(), b.templates.size());
  // The unclipped templates of a render share its NCC match (LinearFamily); the reference's
  // templates, plain images, are each matched on their own.
  const auto shared = std::count_if(
      a.templates.begin(), a.templates.end(), [](const auto& t) { return t.shared_match; });
  EXPECT_GT(shared, 6);
  EXPECT_LT(shared, 36);
  for (std::size_t i = 0; i < a.templates.size(); ++i) {
    EXPECT_FALSE(b.templates[i].shared_match);
    EXPECT_EQ(a.templates[i].real_crop, b.templates[i].real_crop) << a.templates[i].id;
    EXPECT_NEAR(a.templates[i].ncc_peak, b.templates[i].ncc_peak, 1e-5) << a.templates[i].id;
    EXPECT_NEAR(a.templates[i].nrmse, b.templates[i].nrmse, 1e-6 * b.templates[i].nrmse);
  }
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].id, b.candidates[i].id);  // the same M templates, in order
    EXPECT_NEAR(a.candidates[i].ssim, b.candidates[i].ssim, 1e-5);
  }
  ASSERT_EQ(a.best.size(), b.best.size());
  for (std::size_t i = 0; i < a.best.size(); ++i) {
    EXPECT_EQ(a.best[i].id, b.best[i].id);
    EXPECT_EQ(a.best[i].noise.index, b.best[i].noise.index);
  }
  EXPECT_EQ(a.best.front().id, "minnaert_albedo0.12_E1361_pose1");
}

}  // namespace
}  // namespace celestim
