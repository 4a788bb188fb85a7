// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// `celestim postproc DATASET_IN -o DATASET_OUT --size M --repeat K [--seed N]`: every sample of
// a dataset written by `celestim render` (render/job_runner.h) through the S0 → S1 → S2 pipeline,
// K times with K random paddings. For output sample j = K · (input sample) + k it writes,
// atomically:
//   OUT/img/NNNNNN.png          S2 image (8/16-bit input; float input gives img/NNNNNN.tiff)
//   OUT/labels/KEY/NNNNNN.png|tiff  every L2 map of the input, resampled (MapPolicyFor)
//   OUT/transform/NNNNNN.json   the PostprocTransform (postproc/transform.h)
//   OUT/l1_s2/NNNNNN.json       the L1 point labels moved to S2 (postproc/labels.h), when the
//                               input has an L1 record
//   OUT/manifest.jsonl          one line per output sample with its files and its source
//   OUT/postproc_run.json       the options, the map policies, the inputs skipped and why
// With `resume`, an input whose K outputs all exist is not read again; the run record must then
// hold the same options (else InputError), so a resumed dataset is the one an uninterrupted run
// would have written, bit for bit (every draw is counter-based on seed, sample and repeat).

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "postproc/pipeline.h"
#include "postproc/transform.h"

namespace celestim {

enum class EmptyImagePolicy {
  kSkip,   // an image with no body (all background) is left out and listed in the run record
  kError,  // ... is an InputError
};

// "skip" / "error"; the parser throws InputError naming `field`.
std::string EmptyImagePolicyName(EmptyImagePolicy policy);
EmptyImagePolicy ParseEmptyImagePolicy(const std::string& name, const std::string& field);

struct PostprocOptions {
  std::string input_dir;   // a `celestim render` output (manifest.jsonl, else img/, labels/, l1/)
  std::string output_dir;  // must differ from input_dir
  // Take the S0 images from this folder instead of the dataset's img/ (e.g. `celestim noise`
  // output): NNNNNN.png, .tif or .tiff, matched by the input image's file name.
  std::string image_dir;
  PipelineOptions pipeline;  // output size, threshold, blobs, γ, padding, background
  int repeat = 1;            // K random paddings per input image
  std::uint64_t seed = 0;    // α of repeat k of sample s is drawn from stream (seed, s, k)
  Interpolation float_map_interpolation = Interpolation::kArea;  // area, bilinear or nearest
  EmptyImagePolicy on_empty = EmptyImagePolicy::kSkip;
  bool resume = false;
  bool progress = true;  // progress bar on standard error
  // Throws InputError naming the field.
  void Check() const;
};

// Every option that changes the output, as written to the run record.
nlohmann::json PostprocOptionsToJson(const PostprocOptions& options);

struct PostprocSampleFiles {
  std::string image, transform_json, labels_json;  // labels_json "" without an L1 input
  std::map<std::string, std::string> labels;       // map key → path
  std::vector<std::string> All() const;
};

struct PostprocSampleResult {
  std::size_t index = 0;            // output sample j
  std::uint64_t source_sample = 0;  // input sample
  int repeat = 0;                   // k
  bool resumed = false;             // outputs already present, not recomputed
  std::string source_image;
  PostprocSampleFiles files;
};

struct SkippedInput {
  std::uint64_t source_sample = 0;
  std::string image;
  std::string reason;
};

struct PostprocRunResult {
  std::size_t inputs = 0;
  std::vector<PostprocSampleResult> samples;
  std::vector<SkippedInput> skipped;
  std::map<std::string, std::string> map_policies;  // map key → DescribeMapPolicy
  double seconds = 0;
};

// Throws InputError / ConfigError: bad options, unreadable dataset or file, label maps whose size
// differs from their image, an empty image under EmptyImagePolicy::kError.
PostprocRunResult RunPostproc(const PostprocOptions& options);

}  // namespace celestim
