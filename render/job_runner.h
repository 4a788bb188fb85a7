// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Renders every sample of a job into an output directory:
//   DIR/img/NNNNNN.png        image, bit_depth bits, radiance / radiance_full_scale
//   DIR/radiance/NNNNNN.tiff  float32 radiance, W m⁻² sr⁻¹ (when outputs.radiance_tiff)
// NNNNNN is the 0-based sample index. Every file is written atomically. With `resume`, a sample
// whose outputs all exist is skipped, so an interrupted run continues where it stopped.

#include <string>
#include <vector>

#include "core/render_job.h"
#include "render/renderer.h"

namespace celestim {

struct JobRunOptions {
  std::string output_dir;
  bool resume = false;   // skip samples whose outputs already exist
  int num_threads = 0;   // 0: every core
  bool progress = true;  // progress bar on standard error
};

struct SampleResult {
  std::size_t index = 0;
  bool skipped = false;  // resumed: outputs already present
  RenderStats stats;
  float max_radiance = 0;
  std::vector<std::string> files;
};

struct JobRunResult {
  std::vector<SampleResult> samples;
  double build_seconds = 0;  // meshes and BVHs
  std::size_t total_faces = 0;
};

// The output paths of one sample.
std::vector<std::string> SampleOutputFiles(const SceneDesc& scene,
                                           const std::string& output_dir,
                                           std::size_t index);

// Builds every body mesh first (so bad input fails before anything is written), then renders.
JobRunResult RunRenderJob(const RenderJob& job, const JobRunOptions& options);

}  // namespace celestim
