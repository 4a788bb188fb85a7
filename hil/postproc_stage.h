// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The post-processing stage of a HIL run (bench.json "postproc", docs/hil.md): the S0 → S1 → S2
// crop and resize of postproc/ (the CORTO paper's Section 2.5) on each acquired image, with the
// renderer's L1 point labels carried to S2 by the exact transforms of Appendix A. The acquired
// image must be in rendered pixels (the noise-only path, or a bench with a calibration folder:
// its transform is the identity), since the L1 labels are.

#include <cstdint>
#include <optional>

#include "hil/stages.h"
#include "postproc/pipeline.h"

namespace celestim {

class JsonReader;

// Reads bench.json's "postproc" block: output_size_px ([M_u, M_v] or M), threshold {method:
// "otsu" | "fixed", value}, num_blobs, connectivity, min_blob_area_px, gamma_policy, box_margin,
// padding, background {mode, value}, image_interpolation (names as in postproc/pipeline.h).
// Throws ConfigError naming the file and the field.
PipelineOptions ReadPostprocOptions(const JsonReader& node);

class PostprocStage {
 public:
  // `seed` keys the padding draws: sample i uses PaddingKey{seed, i, 0}.
  PostprocStage(const PipelineOptions& options, std::uint64_t seed);

  // Replaces acquired.image by its S2 image and sets acquired.postproc to {"transform": the S0 →
  // S2 record, "labels_s2": the S2 point labels (null without an L1 record)}; records the time
  // as stage "postproc". A calibrated grab (its transform names both cameras) is first resampled
  // into rendered pixels. Throws FrameDropped when the image shows no body, InputError when the
  // acquired image is neither in rendered pixels nor resamplable.
  void Apply(const RenderedImage& rendered, AcquiredImage& acquired);

 private:
  void ResampleIntoRenderedPixels(AcquiredImage& acquired);

  PipelineOptions options_;
  std::uint64_t seed_;
  PipelineWorkspace workspace_;
  std::string resample_key_;  // the cameras the maps below are for
  cv::Mat resample_x_, resample_y_;
};

}  // namespace celestim
