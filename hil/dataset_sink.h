// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The dataset of an open-loop run. Each sample is one folder, complete or absent:
//   DATASET/samples/NNNNNN/image.png       the bench's image (8 or 16 bits)
//   DATASET/samples/NNNNNN/l1.json         the renderer's L1 labels
//   DATASET/samples/NNNNNN/labels/KEY.png|tiff   L2 maps the scene asks for
//   DATASET/samples/NNNNNN/transform.json  rendered pixel → image pixel, pose set, frame id,
//                                          per-stage timings
//   DATASET/samples/NNNNNN/sample.json     the sample's manifest line
//   DATASET/manifest.jsonl                 every published sample's line (core/sample_layout.h),
//                                          rewritten by WriteManifest() when a run ends, so
//                                          `celestim postproc` and `validate` read the dataset
// A sample is written into DATASET/.partial/NNNNNN.<pid>/ and renamed into samples/ in one
// rename(2), so a killed run leaves no partial sample under samples/; leftovers in .partial/ are
// removed when a run (re)starts. DATASET/run.json fingerprints the scenes so that a resumed run
// cannot mix two trajectories.

#include <cstddef>
#include <string>

#include "hil/stages.h"

namespace celestim {

class DatasetSink {
 public:
  // Creates DATASET, clears DATASET/.partial, and checks (or writes) run.json: resuming with a
  // different scene list or count is an InputError.
  DatasetSink(std::string output_dir,
              const std::string& scenes_fingerprint,
              std::size_t num_samples,
              int png_compression);

  std::string SampleDir(std::size_t index) const;
  bool Has(std::size_t index) const;
  // Writes every file, then publishes the sample with one rename. Returns the seconds it took.
  double Write(const RenderedImage& rendered, const AcquiredImage& acquired);
  // Rewrites manifest.jsonl from the published samples (also after an interrupted run).
  void WriteManifest() const;

  const std::string& output_dir() const { return output_dir_; }

 private:
  std::string output_dir_;
  int png_compression_;
};

// A fingerprint of a pose list (FNV-1a of its JSON), for run.json.
std::string ScenesFingerprint(const GeometryDesc& scenes);

}  // namespace celestim
