// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Small datasets for the tests: a geodesic sphere seen from random directions, with labels,
// noise and post-processing, and functions that compare output trees byte for byte.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "dataset/generator.h"

namespace celestim::testing {

namespace fs = std::filesystem;

struct SmallDataset {
  int samples = 12;
  int size_px = 64;
  bool noise = true;
  bool postproc = true;
  std::string labels = R"(["mask_lit", "depth_z", "normal_camera", "l1"])";
  std::string material =
      R"({"model": "lambert", "albedo": {"dist": "uniform", "min": 0.05, "max": 0.4}})";
  std::string extra_scene_outputs = "";
};

inline std::string DatasetJson(const SmallDataset& d) {
  std::ostringstream json;
  json << R"({
  "samples": )"
       << d.samples << R"(,
  "seed": 1234,
  "scene": {
    "camera": {"resolution_px": [)"
       << d.size_px << ", " << d.size_px << R"(], "fov_deg": 20},
    "sun": {"irradiance_W_m2": {"dist": "uniform", "min": 900, "max": 1400}},
    "image": {"bit_depth": 16, "radiance_full_scale_W_m2_sr": 300},
    "outputs": {"image_png": true)"
       << d.extra_scene_outputs << R"(}
  },
  "body": {"name": "ball", "shape": {"sphere": {"radius_m": 500, "frequency": 12}},
           "material": )"
       << d.material << R"(},
  "viewpoint": {
    "range_m": {"dist": "uniform", "min": 3000, "max": 5000},
    "direction": {"mode": "sphere"},
    "body_rotation": {"mode": "uniform"},
    "sun": {"phase_deg": {"dist": "uniform", "min": 0, "max": 120}}
  },
  "labels": )"
       << d.labels;
  if (d.noise) {
    json << R"(,
  "noise": {"generic_noise": {"type": "gaussian", "mean": 0,
                              "variance": {"dist": "log_uniform", "min": 1e-6, "max": 1e-4}},
            "dead_pixels": {"count": 3, "value": 0}})";
  }
  if (d.postproc)
    json << R"(,
  "postproc": {"size_px": 32, "repeat": 2})";
  json << "\n}\n";
  return json.str();
}

inline std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// Relative path → bytes of every regular file under `dir`, except the ones under `skip`.
inline std::map<std::string, std::string> TreeBytes(const fs::path& dir,
                                                    const std::string& skip = "slurm") {
  std::map<std::string, std::string> tree;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string relative = fs::relative(entry.path(), dir).generic_string();
    if (!skip.empty() && relative.starts_with(skip + "/")) continue;
    tree[relative] = ReadBytes(entry.path());
  }
  return tree;
}

// Expects two trees to hold the same files with the same bytes (names listed on failure).
inline void ExpectSameTrees(const fs::path& a, const fs::path& b) {
  const auto ta = TreeBytes(a), tb = TreeBytes(b);
  std::size_t differing = 0;
  for (const auto& [name, bytes] : ta) {
    const auto it = tb.find(name);
    if (it == tb.end()) {
      ADD_FAILURE() << name << " only in " << a;
    } else if (it->second != bytes) {
      ADD_FAILURE() << name << " differs";
      ++differing;
    }
  }
  for (const auto& [name, bytes] : tb) {
    if (!ta.count(name)) ADD_FAILURE() << name << " only in " << b;
  }
  EXPECT_EQ(ta.size(), tb.size());
  EXPECT_EQ(differing, 0u);
}

// Shard k of n of `config` into `out`, two threads, no progress bar.
inline GenerateResult GenerateShard(const DatasetConfig& config,
                                    const fs::path& out,
                                    int k = 1,
                                    int n = 1,
                                    ParallelMode mode = ParallelMode::kSamples) {
  GenerateOptions options;
  options.output_dir = out.string();
  options.shard = k;
  options.shard_count = n;
  options.num_threads = 2;
  options.parallel = mode;
  options.progress = false;
  return GenerateDataset(config, options);
}

// A fresh directory under the system temporary directory, removed at the end of the test.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("celestim_dataset_") + info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  fs::path dir_;
};

}  // namespace celestim::testing
