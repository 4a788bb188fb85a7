// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "validation/pipeline.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/procedural_body.h"
#include "render/renderer.h"
#include "validation/metrics.h"

namespace celestim {
namespace {

struct Sweep {
  std::string model;
  double albedo;
  double irradiance;
  std::string Id() const {
    return model + "_a" + std::to_string(albedo).substr(0, 4) + "_E" +
           std::to_string(static_cast<int>(irradiance));
  }
};

cv::Mat RenderTemplate(const Sweep& s, const Eigen::Vector3d& camera_offset) {
  static const auto mesh = [] {
    ProceduralAsteroidOptions o;
    o.seed = 11;
    o.frequency = 40;
    o.mean_radius_m = 1.0;
    return std::make_shared<const TriangleMesh>(MakeProceduralAsteroid(o));
  }();
  Renderer local;
  ReflectanceDesc material{s.model, {{"albedo", s.albedo}}};
  local.AddBody(mesh, material, 1);
  SceneDesc scene;
  scene.camera = CameraModel(128, 128, 300, 300, 64, 64);
  scene.sun.irradiance_W_m2 = s.irradiance;
  scene.image.radiance_full_scale_W_m2_sr = 1000.0 / 3.14159265358979;
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = Eigen::Vector3d(0, -8, 0) + camera_offset;
  sample.camera.orientation = LookAt(sample.camera.position_m, camera_offset, {0, 0, 1});
  sample.sun.direction = Eigen::Vector3d(-0.7, -0.5, 0.5).normalized();
  cv::Mat radiance = local.Render(scene, sample).radiance;
  radiance /= scene.RadianceFullScale();
  cv::Mat clipped = cv::min(cv::max(radiance, 0.0f), 1.0f);
  return clipped;
}

TEST(Validation, RanksTheTrueTemplateAndNoiseFirst) {
  std::vector<Sweep> sweep;
  for (const char* model : {"lambert", "lommel_seeliger"}) {
    for (double albedo : {0.05, 0.15, 0.45}) {
      for (double irradiance : {1000.0, 2000.0}) sweep.push_back({model, albedo, irradiance});
    }
  }
  const Sweep truth{"lommel_seeliger", 0.15, 1000.0};
  // The "real" image: the true parameters seen with a small pose error, plus Table 1 noise.
  ValidationOptions options;
  options.top_m = static_cast<int>(sweep.size());
  options.top_l = 3;
  options.seed = 1;
  const auto grid = NoiseGrid(options);
  ASSERT_EQ(grid.size(), 192u);
  const NoiseCombination true_noise = grid[1 * 48 + 1 * 16 + 1 * 4 + 1];  // 0.09, 1e-4, 0.8, 1.17
  const cv::Mat clean_real = RenderTemplate(truth, Eigen::Vector3d(0.07, 0, -0.05));
  const cv::Mat real = NoisyCrop(clean_real, true_noise, /*seed=*/999, "real");

  std::vector<TemplateSource> templates;
  for (const Sweep& s : sweep) {
    templates.push_back({s.Id(), [s] { return RenderTemplate(s, Eigen::Vector3d::Zero()); }});
  }
  const ValidationReport report = RunValidation(real, templates, options);
  ASSERT_EQ(report.candidates.size(), sweep.size() * 192);
  ASSERT_FALSE(report.best.empty());
  std::printf("best: %s combination %d (SSIM %.4f); truth %s combination %d\n",
              report.best[0].id.c_str(),
              report.best[0].noise.index,
              report.best[0].ssim,
              truth.Id().c_str(),
              true_noise.index);
  EXPECT_EQ(report.best[0].id, truth.Id());
  // Mean, blur and brightness by SSIM, the Gaussian variance by the noise level.
  EXPECT_EQ(report.best[0].noise.index, true_noise.index);
  EXPECT_EQ(report.best[0].noise.gaussian_mean, true_noise.gaussian_mean);
  EXPECT_EQ(report.best[0].noise.gaussian_variance, true_noise.gaussian_variance);
  EXPECT_EQ(report.best[0].noise.blur_sigma_px, true_noise.blur_sigma_px);
  EXPECT_EQ(report.best[0].noise.brightness_gain, true_noise.brightness_gain);
  // One candidate per (template, mean, blur, brightness) survives the noise-level match.
  std::size_t matched = 0;
  for (const CandidateScore& c : report.candidates) matched += c.noise_level_match;
  EXPECT_EQ(matched, report.candidates.size() / options.gaussian_variances.size());

  // The paper's SSIM-only ranking cannot tell the variance: the template's noise is independent
  // of the real image's and only lowers SSIM's covariance term, so the smallest variance wins.
  ValidationOptions ssim_only = options;
  ssim_only.match_noise_level = false;
  const ValidationReport paper = RunValidation(real, templates, ssim_only);
  ASSERT_FALSE(paper.best.empty());
  EXPECT_EQ(paper.best[0].id, truth.Id());
  EXPECT_EQ(paper.best[0].noise.gaussian_variance, options.gaussian_variances.front());
  EXPECT_EQ(paper.best[0].noise.blur_sigma_px, true_noise.blur_sigma_px);
  // NCC absorbed the pose error: the match is offset from the template's crop position.
  for (const TemplateScore& t : report.templates)
    EXPECT_TRUE(t.usable) << t.id << ": " << t.problem;

  const auto dir = std::filesystem::temp_directory_path() / "celestim_validation_report";
  std::filesystem::remove_all(dir);
  WriteValidationReport(report, real, templates, options, dir.string());
  for (const char* f : {"templates.csv",
                        "candidates.csv",
                        "best.md",
                        "report.json",
                        "mosaic.png",
                        "histograms.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  std::filesystem::remove_all(dir);
}

// Each variance of the grid is recovered when it is the real image's (the others held fixed).
TEST(Validation, NoiseLevelRecoversEveryVarianceOfTheGrid) {
  const Sweep truth{"lambert", 0.15, 1000.0};
  const Sweep other{"lambert", 0.45, 1000.0};
  ValidationOptions options;
  options.top_m = 2;
  options.top_l = 1;
  const std::vector<NoiseCombination> grid = NoiseGrid(options);
  const cv::Mat clean_real = RenderTemplate(truth, Eigen::Vector3d(0.05, 0, 0.03));
  const std::vector<TemplateSource> templates = {
      {truth.Id(), [truth] { return RenderTemplate(truth, Eigen::Vector3d::Zero()); }},
      {other.Id(), [other] { return RenderTemplate(other, Eigen::Vector3d::Zero()); }}};
  for (int variance = 0; variance < 3; ++variance) {
    const NoiseCombination true_noise = grid[2 * 48 + variance * 16 + 2 * 4 + 0];
    const cv::Mat real = NoisyCrop(clean_real, true_noise, /*seed=*/7 + variance, "real");
    const ValidationReport report = RunValidation(real, templates, options);
    ASSERT_EQ(report.best.size(), 1u);
    EXPECT_EQ(report.best[0].id, truth.Id());
    // At the grid's largest variance (σ ≈ 0.03) the noise hides the difference between blur
    // 0.8 and 1.0 px, so blur is only asserted below it.
    const NoiseCombination& found = report.best[0].noise;
    EXPECT_EQ(found.gaussian_variance, true_noise.gaussian_variance);
    EXPECT_EQ(found.gaussian_mean, true_noise.gaussian_mean);
    EXPECT_EQ(found.brightness_gain, true_noise.brightness_gain);
    if (variance < 2) {
      EXPECT_EQ(found.blur_sigma_px, true_noise.blur_sigma_px);
    }
    EXPECT_TRUE(variance == 2 || found.index == true_noise.index)
        << "variance " << true_noise.gaussian_variance << " found mean "
        << report.best[0].noise.gaussian_mean << " variance "
        << report.best[0].noise.gaussian_variance << " blur " << report.best[0].noise.blur_sigma_px
        << " gain " << report.best[0].noise.brightness_gain;
  }
}

TEST(Validation, BlankTemplatesAreReportedNotFatal) {
  ValidationOptions options;
  cv::Mat real(32, 32, CV_32F);
  cv::randu(real, 0.4f, 0.6f);  // some structure: a uniform real image is refused (below)
  std::vector<TemplateSource> templates = {
      {"blank", [] { return cv::Mat(cv::Mat::zeros(32, 32, CV_32F)); }}};
  const ValidationReport report = RunValidation(real, templates, options);
  ASSERT_EQ(report.templates.size(), 1u);
  EXPECT_FALSE(report.templates[0].usable);
  EXPECT_TRUE(report.best.empty());
  options.top_m = 0;
  EXPECT_THROW(RunValidation(real, templates, options), InputError);
}

TEST(Validation, AUniformRealImageIsRefusedAsUndefined) {
  const ValidationOptions options;
  std::vector<TemplateSource> templates = {{"disk", [] {
                                              cv::Mat t = cv::Mat::zeros(32, 32, CV_32F);
                                              cv::circle(t, {16, 16}, 8, cv::Scalar(0.8), -1);
                                              return t;
                                            }}};
  for (const float level : {0.0f, 0.5f}) {
    const cv::Mat uniform = cv::Mat::zeros(32, 32, CV_32F) + level;
    try {
      RunValidation(uniform, templates, options);
      FAIL() << "a uniform real image of " << level << " was matched";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("uniform"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("NCC is undefined"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace celestim
