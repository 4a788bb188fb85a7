// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// `celestim postproc` over a dataset written by the renderer: the files, the manifest, K
// repeats, resuming, and inputs without a body.

#include "postproc/runner.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "render/job_runner.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<nlohmann::json> ReadManifest(const fs::path& dir) {
  std::ifstream in(dir / "manifest.jsonl");
  std::vector<nlohmann::json> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

// Every file of a dataset folder, by relative path, with its bytes.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = fs::relative(e.path(), dir).string();
    if (e.is_regular_file() && name != "manifest.jsonl" && name != "postproc_run.json") {
      files[name] = ReadBytes(e.path().string());
    }
  }
  return files;
}

class PostprocRunner : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: CTest runs the tests of this suite in parallel processes.
    root_ = fs::temp_directory_path() / ("celestim_postproc_runner_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    RenderJob job;
    job.scene.camera = CameraModel(96, 80, 300, 300, 48, 40);
    job.scene.sun.irradiance_W_m2 = 1000.0;
    job.scene.outputs.labels = {
        "l1", "mask_silhouette", "instance", "depth_range", "normal_camera", "longitude_latitude"};
    BodyDesc body;
    body.name = "ball";
    body.shape.kind = ShapeDesc::Kind::kSphere;
    body.shape.sphere_frequency = 24;
    body.material = {"lambert", {{"albedo", 0.3}}};
    job.bodies = {body};
    for (const Eigen::Vector3d& target :
         {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.8, 0, 0.3), Eigen::Vector3d(9, 0, 0)}) {
      GeometrySample sample;
      sample.camera.position_m = {0, -12, 0};
      sample.camera.orientation = LookAt(sample.camera.position_m, target, {0, 0, 1});
      sample.bodies = {Pose{}};
      sample.sun.direction = Eigen::Vector3d(0.5, -1, 0.2).normalized();
      job.geometry.samples.push_back(sample);
    }
    RunRenderJob(job, {(root_ / "in").string(), false, 1, false});
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  PostprocOptions Options(const std::string& out) const {
    PostprocOptions o;
    o.input_dir = (root_ / "in").string();
    o.output_dir = (root_ / out).string();
    o.pipeline.output_width_px = o.pipeline.output_height_px = 32;
    o.repeat = 3;
    o.seed = 17;
    o.progress = false;
    return o;
  }

  static fs::path root_;
};

fs::path PostprocRunner::root_;

TEST_F(PostprocRunner, WritesKSamplesPerInputWithTransformsLabelsAndAManifest) {
  const PostprocOptions options = Options("out");
  const PostprocRunResult result = RunPostproc(options);
  EXPECT_EQ(result.inputs, 3u);
  ASSERT_EQ(result.samples.size(), 6u);  // sample 2 has no body in view
  ASSERT_EQ(result.skipped.size(), 1u);
  EXPECT_EQ(result.skipped[0].source_sample, 2u);
  EXPECT_EQ(result.map_policies.at("mask_silhouette/ball"), "nearest");
  EXPECT_EQ(result.map_policies.at("depth_range"), "area over body pixels");
  EXPECT_EQ(result.map_policies.at("longitude"), "area over body pixels, circular mean");
  const auto manifest = ReadManifest(options.output_dir);
  ASSERT_EQ(manifest.size(), 6u);
  for (const nlohmann::json& line : manifest) {
    const std::size_t j = line["sample"];
    EXPECT_EQ(j, line["source_sample"].get<std::size_t>() * 3 + line["repeat"].get<std::size_t>());
    const cv::Mat image = ReadImage(line["image_png"]);
    EXPECT_EQ(image.size(), cv::Size(32, 32));
    EXPECT_EQ(image.type(), CV_16UC1);
    for (const auto& [key, path] : line["labels"].items()) {
      const cv::Mat map = ReadImage(path.get<std::string>());
      EXPECT_EQ(map.size(), cv::Size(32, 32)) << key;
    }
    EXPECT_EQ(ReadImage(line["labels"]["normal_camera"]).type(), CV_32FC3);
    // The stored transform moves the input's L1 CoF to the l1_s2 CoF.
    const PostprocTransform t = ReadTransformFile(line["transform"]);
    EXPECT_EQ(t.repeat, line["repeat"].get<int>());
    const nlohmann::json l1 = ParseJsonFile(
        (fs::path(options.input_dir) / "l1" /
         fs::path(line["source_image"].get<std::string>()).filename().replace_extension(".json"))
            .string());
    const nlohmann::json s2 = ParseJsonFile(line["l1_s2"]);
    EXPECT_EQ(s2["space"], "S2");
    const Eigen::Vector2d cof0(l1["bodies"][0]["centre_of_figure_px"][0],
                               l1["bodies"][0]["centre_of_figure_px"][1]);
    const Eigen::Vector2d cof2(s2["bodies"][0]["cof_px"][0], s2["bodies"][0]["cof_px"][1]);
    EXPECT_LT((t.S0ToS2(cof0) - cof2).norm(), 1e-12);
    EXPECT_EQ(s2["camera"]["width_px"], 32);
  }
  const nlohmann::json record =
      ParseJsonFile((fs::path(options.output_dir) / "postproc_run.json").string());
  EXPECT_TRUE(record["complete"].get<bool>());
  EXPECT_EQ(record["skipped"].size(), 1u);
}

TEST_F(PostprocRunner, IsDeterministicAndResumesToTheSameBytes) {
  PostprocOptions options = Options("a");
  RunPostproc(options);
  const auto first = Snapshot(options.output_dir);
  options.output_dir = (root_ / "b").string();
  RunPostproc(options);
  EXPECT_EQ(Snapshot(options.output_dir), first);
  // Resume after losing one file: only that input is redone, to the same bytes.
  fs::remove(fs::path(options.output_dir) / "labels/depth_range/000004.tiff");
  options.resume = true;
  const PostprocRunResult resumed = RunPostproc(options);
  int recomputed = 0;
  for (const auto& s : resumed.samples) recomputed += !s.resumed;
  EXPECT_EQ(recomputed, 3);
  EXPECT_EQ(Snapshot(options.output_dir), first);
  EXPECT_EQ(ReadManifest(options.output_dir).size(), 6u);
  // Resuming with other options would mix two runs.
  options.seed = 18;
  EXPECT_THROW(RunPostproc(options), InputError);
}

TEST_F(PostprocRunner, ReadsDatasetsWithoutAManifestAndImagesFromAnotherFolder) {
  const PostprocOptions reference = Options("ref");
  RunPostproc(reference);
  const fs::path copy = root_ / "copy";
  fs::copy(root_ / "in", copy, fs::copy_options::recursive);
  fs::remove(copy / "manifest.jsonl");
  fs::rename(copy / "img", root_ / "noisy");
  PostprocOptions options = Options("from_copy");
  options.input_dir = copy.string();
  fs::create_directories(copy / "img");  // the images are elsewhere
  for (const auto& e : fs::directory_iterator(root_ / "noisy")) {
    fs::copy_file(e.path(), copy / "img" / e.path().filename());
  }
  options.image_dir = (root_ / "noisy").string();
  RunPostproc(options);
  EXPECT_EQ(Snapshot(options.output_dir), Snapshot(reference.output_dir));
}

TEST_F(PostprocRunner, EmptyImagesCanBeErrorsAndBadOptionsAreNamed) {
  PostprocOptions options = Options("strict");
  options.on_empty = EmptyImagePolicy::kError;
  EXPECT_THROW(RunPostproc(options), InputError);
  options = Options("same");
  options.output_dir = options.input_dir;
  EXPECT_THROW(RunPostproc(options), InputError);
  options = Options("bad");
  options.repeat = 0;
  try {
    RunPostproc(options);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("repeat"), std::string::npos);
  }
  options = Options("missing");
  options.input_dir = (root_ / "nothing").string();
  EXPECT_THROW(RunPostproc(options), InputError);
}

}  // namespace
}  // namespace celestim
