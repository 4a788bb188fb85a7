// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/noise_runner.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/image_io.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("celestim_noise_runner_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

cv::Mat Gradient(int type) {
  cv::Mat image(40, 60, CV_32FC1);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) image.at<float>(r, c) = (r + c) / 100.0f;
  }
  cv::Mat out;
  image.convertTo(out, type, type == CV_8UC1 ? 255 : (type == CV_16UC1 ? 65535 : 1));
  return out;
}

constexpr const char* kConfig = R"({
  "seed": 4,
  "gaussian_blur": {"sigma_px": {"dist": "uniform", "min": 0.5, "max": 2}},
  "generic_noise": {"type": "gaussian", "variance": 1e-3},
  "dead_buckets": {"rows": 1}
})";

struct Folder {
  fs::path dir;
  fs::path input;
  fs::path config;
};

Folder MakeFolder(const std::string& name) {
  Folder f;
  f.dir = TempDir(name);
  f.input = f.dir / "in";
  fs::create_directories(f.input);
  WritePng((f.input / "a.png").string(), Gradient(CV_8UC1));
  WritePng((f.input / "b.png").string(), Gradient(CV_16UC1));
  WriteFloatTiff((f.input / "c.tiff").string(), Gradient(CV_32FC1));
  WriteText(f.input / "notes.txt", "not an image");
  f.config = f.dir / "noise.json";
  WriteText(f.config, kConfig);
  return f;
}

TEST(RunNoiseOnPath, FolderWritesImagesLabelsAndHistograms) {
  const Folder f = MakeFolder("folder");
  NoiseRunOptions options;
  options.input = f.input.string();
  options.config_file = f.config.string();
  options.output = (f.dir / "out").string();
  options.histograms = true;
  options.progress = false;
  const NoiseRunResult run = RunNoiseOnPath(options);
  EXPECT_EQ(run.run_seed, 4u);  // from the Noise JSON
  ASSERT_EQ(run.images.size(), 3u);
  EXPECT_EQ(ReadImage((f.dir / "out" / "a.png").string()).type(), CV_8UC1);
  EXPECT_EQ(ReadImage((f.dir / "out" / "b.png").string()).type(), CV_16UC1);
  EXPECT_EQ(ReadImage((f.dir / "out" / "c.tiff").string()).type(), CV_32FC1);
  EXPECT_TRUE(fs::exists(f.dir / "out" / "a.histogram.png"));
  const nlohmann::json labels = ReadJson(f.dir / "out" / "a.noise.json");
  EXPECT_EQ(labels["run_seed"], 4u);
  EXPECT_EQ(labels["image_seed"], run.images[0].image_seed);
  const double sigma = labels["sampled"]["/gaussian_blur/sigma_px"].get<double>();
  EXPECT_TRUE(sigma >= 0.5 && sigma <= 2);
  EXPECT_EQ(labels["noise"]["gaussian_blur"]["sigma_px"][0].get<double>(), sigma);
  EXPECT_EQ(labels["applied_steps"],
            nlohmann::json({"gaussian_blur", "generic_noise", "dead_buckets"}));
  ASSERT_EQ(labels["dead_rows"].size(), 1u);
  const int dead_row = labels["dead_rows"][0];
  EXPECT_EQ(cv::countNonZero(ReadImage((f.dir / "out" / "a.png").string()).row(dead_row)), 0);
  // Different images draw different values.
  EXPECT_NE(ReadJson(f.dir / "out" / "b.noise.json")["sampled"], labels["sampled"]);
  fs::remove_all(f.dir);
}

TEST(RunNoiseOnPath, SingleFileMatchesFolderRunAndThreadCount) {
  const Folder f = MakeFolder("single");
  NoiseRunOptions folder;
  folder.input = f.input.string();
  folder.config_file = f.config.string();
  folder.output = (f.dir / "out").string();
  folder.seed = 17;
  folder.progress = false;
  RunNoiseOnPath(folder);
  NoiseRunOptions single = folder;
  single.input = (f.input / "b.png").string();
  single.output = (f.dir / "single.png").string();
  single.num_threads = 1;
  const NoiseRunResult run = RunNoiseOnPath(single);
  ASSERT_EQ(run.images.size(), 1u);
  EXPECT_EQ(run.images[0].output, single.output);
  EXPECT_EQ(run.images[0].labels, (f.dir / "single.noise.json").string());
  const cv::Mat a = ReadImage((f.dir / "out" / "b.png").string());
  const cv::Mat b = ReadImage(single.output);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  single.seed = 18;
  RunNoiseOnPath(single);
  EXPECT_GT(cv::norm(a, ReadImage(single.output), cv::NORM_INF), 0.0);
  // The result type decides the extension of a named output file.
  single.input = (f.input / "c.tiff").string();
  EXPECT_THROW(RunNoiseOnPath(single), InputError);
  fs::remove_all(f.dir);
}

TEST(RunNoiseOnPath, SensorConfigTurnsElectronTiffsIntoDn) {
  const fs::path dir = TempDir("sensor");
  WriteFloatTiff((dir / "e.tiff").string(), Gradient(CV_32FC1) * 20000);
  WriteText(dir / "noise.json", R"({"sensor": {"gain_dn_per_e": 0.1, "bit_depth": 12}})");
  NoiseRunOptions options;
  options.input = (dir / "e.tiff").string();
  options.config_file = (dir / "noise.json").string();
  options.output = (dir / "out").string();
  options.histograms = true;
  const NoiseRunResult run = RunNoiseOnPath(options);
  ASSERT_EQ(run.images.size(), 1u);
  EXPECT_EQ(run.images[0].output, (dir / "out" / "e.png").string());
  const cv::Mat dn = ReadImage(run.images[0].output);
  EXPECT_EQ(dn.type(), CV_16UC1);
  double hi = 0;
  cv::minMaxLoc(dn, nullptr, &hi);
  EXPECT_LE(hi, 4095);
  EXPECT_GT(hi, 1500);
  fs::remove_all(dir);
}

TEST(RunNoiseOnPath, BadInputsFailBeforeWriting) {
  const Folder f = MakeFolder("errors");
  NoiseRunOptions options;
  options.input = f.input.string();
  options.config_file = f.config.string();
  options.output = (f.dir / "out").string();
  options.progress = false;
  WriteText(f.dir / "bad.json", R"({"gaussian_blur": {"sigma_px": -1}})");
  options.config_file = (f.dir / "bad.json").string();
  EXPECT_THROW(RunNoiseOnPath(options), ConfigError);
  EXPECT_FALSE(fs::exists(f.dir / "out"));
  options.config_file = f.config.string();
  options.output = f.input.string();
  EXPECT_THROW(RunNoiseOnPath(options), InputError);  // would write into its own input folder
  options.input = (f.dir / "missing").string();
  EXPECT_THROW(RunNoiseOnPath(options), InputError);
  // Two inputs whose outputs would share a name.
  WriteFloatTiff((f.input / "a.tiff").string(), Gradient(CV_32FC1));
  options.input = f.input.string();
  options.output = (f.dir / "out").string();
  EXPECT_THROW(RunNoiseOnPath(options), InputError);
  fs::remove_all(f.dir);
}

}  // namespace
}  // namespace celestim
