// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Joining, checking and describing a generated dataset (dataset/generator.h):
//   AssembleDataset  `celestim dataset merge DIR [SHARD_DIR...]`: every sample's manifest line
//                    from DIR and the other shard directories (whose files are hard-linked, or
//                    copied, into DIR), refusing gaps and conflicting duplicates; then writes
//                    DIR/manifest.jsonl (one line per sample, in order), DIR/labels.csv (viewpoint
//                    and L1 summary per sample) and DIR/card/ (dataset_card.json, README.md,
//                    histograms/*.png of every drawn parameter).
//   VerifyDataset    `celestim dataset verify DIR`: the manifest is complete and matches the
//                    per-sample lines, every file exists, no temporary file is left, and a random
//                    subset of samples regenerated elsewhere is identical byte for byte.
// Every output is deterministic (no dates or host names), so a sharded, merged dataset is the
// same bytes as one made in a single run.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace celestim {

struct MergeResult {
  std::size_t samples = 0;
  std::size_t linked_samples = 0;        // brought in from other directories
  std::size_t identical_duplicates = 0;  // the same sample, same bytes, in several directories
  std::size_t removed_temporaries = 0;
};

// `dirs[0]` is the destination. Throws InputError for different configs, gaps or conflicting
// duplicates (listing the first sample indices concerned).
MergeResult AssembleDataset(const std::vector<std::string>& dirs);

struct VerifyOptions {
  std::string dir;
  std::size_t count = 8;   // samples regenerated (all when larger than the dataset)
  std::uint64_t seed = 0;  // which ones
  int num_threads = 0;
};

struct VerifyResult {
  std::size_t samples = 0;
  std::vector<std::size_t> regenerated;
  std::vector<std::string> problems;  // empty: verified
  bool Ok() const { return problems.empty(); }
};

VerifyResult VerifyDataset(const VerifyOptions& options);

// celestim's version as built: PROJECT_VERSION and `git describe` at configure time.
std::string SoftwareVersion();

}  // namespace celestim
