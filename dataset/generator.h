// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// `celestim dataset generate DATASET.json -o DIR [--shard K/N]`. Sample i (0-based) writes, each
// file atomically (core/image_io.h), paths relative to DIR:
//   img/NNNNNN.png, radiance/…, labels/KEY/NNNNNN.png|tiff, l1/NNNNNN.json  (render/job_runner.h)
//   noise/NNNNNN.json          the noise drawn and applied (with a "noise" block)
//   s2/img|labels|transform|l1/JJJJJJ.*  post-processed repeats j = K·i + k (with "postproc")
//   manifest.d/NNNNNN.json     its manifest line, written LAST: a sample is complete exactly when
//                              its line exists, so a killed run leaves whole samples or none
// plus dataset.json (the config, checked on resume). A run that covers every sample (shard 1/1)
// then assembles manifest.jsonl, labels.csv and card/ (dataset/assemble.h); shards leave that to
// `celestim dataset merge`. A rerun skips complete samples and removes the temporary files that a
// killed run of the same shard left behind.

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "dataset/dataset_config.h"

namespace celestim {

enum class ParallelMode {
  kSamples,  // one renderer per thread, samples rendered and written concurrently
  kTiles,    // one renderer using every thread on the tiles of one sample at a time
};
// "samples" / "tiles"; throws InputError naming `field` otherwise.
ParallelMode ParseParallelMode(const std::string& name, const std::string& field);

struct GenerateOptions {
  std::string output_dir;
  int shard = 1;  // K of N, 1-based
  int shard_count = 1;
  int num_threads = 0;  // 0: every core
  // Measured as fast as samples in parallel with a third less memory (docs/dataset.md).
  ParallelMode parallel = ParallelMode::kTiles;
  bool progress = true;
  // Called after each sample written with (samples done, samples to do in this run), one call at
  // a time (from the worker threads). An exception it throws stops the run as an error does.
  std::function<void(std::size_t done, std::size_t total)> on_sample = nullptr;
};

struct GenerateResult {
  std::size_t first = 0, end = 0;  // the shard's samples [first, end)
  std::size_t generated = 0;
  std::size_t skipped = 0;  // complete before the run
  std::size_t removed_temporaries = 0;
  double seconds = 0;
  bool assembled = false;  // manifest and card written (the run covered every sample)
};

// Samples [first, end) of shard K of N: contiguous, sizes differing by at most one.
std::pair<std::size_t, std::size_t> ShardRange(std::size_t num_samples, int shard, int shard_count);
// "K/N" → (K, N); throws InputError naming `field`.
std::pair<int, int> ParseShard(const std::string& text, const std::string& field);

// Relative path of the manifest line of sample i, and of its outputs.
std::string FragmentPath(std::size_t index);
// Every file a manifest line lists (relative paths).
std::vector<std::string> FilesOfManifestLine(const nlohmann::json& line);

// The saved config of an output directory (dataset.json), and the config read back from it.
nlohmann::json DatasetRecord(const DatasetConfig& config);
DatasetConfig ReadDatasetRecord(const std::string& output_dir, bool build_mesh);

// Throws InputError / ConfigError; an error in one sample stops the run after the samples in
// flight (complete samples stay).
GenerateResult GenerateDataset(const DatasetConfig& config, const GenerateOptions& options);

// Renders and writes one sample into `output_dir` (its fragment included). Used by generate and
// by verify, which regenerates samples elsewhere and compares bytes.
class SampleGenerator {
 public:
  SampleGenerator(const DatasetConfig& config, int renderer_threads);
  ~SampleGenerator();
  SampleGenerator(const SampleGenerator&) = delete;
  SampleGenerator& operator=(const SampleGenerator&) = delete;
  // Returns the manifest line.
  nlohmann::json Generate(std::size_t index, const std::string& output_dir);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace celestim
