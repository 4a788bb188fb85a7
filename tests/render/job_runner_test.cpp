// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/job_runner.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "core/errors.h"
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
  job.scene.sensor =
      SensorDesc{0.02, 1e-6, 0.9, 0.6, 550.0, 2e6, {}, nullptr};  // ~1.1e6 e⁻ at the peak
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

// A 32² sphere job of `n` samples, each a little further away.
RenderJob SmallJob(std::size_t n) {
  RenderJob job;
  job.scene.camera = CameraModel(32, 32, 120, 120, 16, 16);
  job.scene.image.bit_depth = 8;
  job.scene.outputs.labels = {"l1", "mask_silhouette"};
  BodyDesc body;
  body.name = "ball";
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.sphere_frequency = 6;
  job.bodies = {body};
  for (std::size_t i = 0; i < n; ++i) {
    GeometrySample sample;
    sample.camera.position_m = {0, 0, -8.0 - 0.1 * static_cast<double>(i)};
    sample.bodies = {Pose{}};
    sample.sun.direction = Eigen::Vector3d(0.2, 0, -1).normalized();
    job.geometry.samples.push_back(sample);
  }
  job.geometry.source_file = "geometry.json";
  return job;
}

std::vector<std::size_t> ManifestSamples(const std::filesystem::path& dir) {
  std::vector<std::size_t> samples;
  std::ifstream in(dir / "manifest.jsonl");
  std::string line;
  while (std::getline(in, line)) {
    const nlohmann::json json = nlohmann::json::parse(line);
    // Every path is relative to the dataset and exists.
    EXPECT_TRUE(std::filesystem::exists(dir / json["image_png"].get<std::string>())) << line;
    EXPECT_TRUE(std::filesystem::exists(dir / json["l1"].get<std::string>())) << line;
    for (const auto& [key, path] : json["labels"].items()) {
      EXPECT_TRUE(std::filesystem::exists(dir / path.get<std::string>())) << key;
    }
    samples.push_back(json["sample"].get<std::size_t>());
  }
  return samples;
}

class JobRunnerRuns : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("celestim_job_runner_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  JobRunOptions Options() const { return {dir_.string(), false, 2, false}; }
  std::filesystem::path dir_;
};

TEST_F(JobRunnerRuns, MaxSamplesWritesThatManyAndAManifestThenResumeCompletes) {
  const RenderJob job = SmallJob(30);
  JobRunOptions options = Options();
  options.max_samples = 10;
  const JobRunResult first = RunRenderJob(job, options);
  EXPECT_TRUE(first.stopped);
  EXPECT_EQ(first.samples.size(), 10u);
  std::vector<std::size_t> expected(10);
  std::iota(expected.begin(), expected.end(), 0);
  EXPECT_EQ(ManifestSamples(dir_), expected);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "img/000010.png"));
  options.resume = true;
  options.max_samples = 0;
  const JobRunResult second = RunRenderJob(job, options);
  EXPECT_FALSE(second.stopped);
  std::size_t skipped = 0;
  for (const SampleResult& s : second.samples) skipped += s.skipped;
  EXPECT_EQ(skipped, 10u);
  EXPECT_EQ(ManifestSamples(dir_).size(), 30u);
}

TEST_F(JobRunnerRuns, SampleRangeRendersOnlyThoseSamples) {
  const RenderJob job = SmallJob(12);
  JobRunOptions options = Options();
  options.first_sample = 3;
  options.end_sample = 7;
  EXPECT_EQ(RunRenderJob(job, options).samples.size(), 4u);
  EXPECT_EQ(ManifestSamples(dir_), (std::vector<std::size_t>{3, 4, 5, 6}));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "img/000002.png"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "img/000007.png"));
  options.first_sample = 12;
  options.end_sample = 20;
  EXPECT_THROW(RunRenderJob(job, options), InputError);
}

TEST_F(JobRunnerRuns, AStopRequestEndsTheRunWithAManifestOfWhatIsComplete) {
  const RenderJob job = SmallJob(5);
  RunRenderJob(job, Options());
  std::filesystem::remove(dir_ / "img/000003.png");  // as a run killed mid-sample leaves it
  const std::atomic<bool> stop{true};
  JobRunOptions options = Options();
  options.resume = true;
  options.stop = &stop;
  const JobRunResult result = RunRenderJob(job, options);
  EXPECT_TRUE(result.stopped);
  EXPECT_EQ(ManifestSamples(dir_), (std::vector<std::size_t>{0, 1, 2, 4}));
}

TEST_F(JobRunnerRuns, ResumeRefusesTheOutputOfAnotherSceneAndCleansStaleTemporaries) {
  RenderJob job = SmallJob(3);
  RunRenderJob(job, Options());
  // A temporary of a process that is gone (pid_max is at most 2²² on Linux).
  const auto stale = dir_ / "img/000001.png.tmp-4194305";
  std::ofstream(stale) << "partial";
  JobRunOptions options = Options();
  options.resume = true;
  RunRenderJob(job, options);
  EXPECT_FALSE(std::filesystem::exists(stale));
  RenderJob other = job;
  other.bodies[0].material.parameters["albedo"] = 0.5;
  try {
    RunRenderJob(other, options);
    FAIL() << "resumed over another scene's output";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("render_run.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("another scene"), std::string::npos) << e.what();
  }
  // Asking for more outputs is the same job.
  RenderJob more = job;
  more.scene.outputs.labels.insert("depth_range");
  EXPECT_NO_THROW(RunRenderJob(more, options));
}

}  // namespace
}  // namespace celestim
