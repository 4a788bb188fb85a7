// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Renders every sample of a job into an output directory:
//   DIR/img/NNNNNN.png        image, bit_depth bits, radiance / radiance_full_scale
//   DIR/radiance/NNNNNN.tiff  float32 radiance, W m⁻² sr⁻¹ (when outputs.radiance_tiff)
//   DIR/electrons/NNNNNN.tiff float32 electrons (when outputs.electrons_tiff)
//   DIR/labels/KEY/NNNNNN.png|tiff  each label map asked for (integer maps PNG, float TIFF)
//   DIR/l1/NNNNNN.json        the L1 record (when "l1" is asked)
//   DIR/manifest.jsonl        one line per sample with every file, rewritten at the end
// NNNNNN is the 0-based sample index. Every file is written atomically. With `resume`, a sample
// whose outputs all exist is skipped, so an interrupted run continues where it stopped.

#include <map>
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

// The files of one sample ("" for outputs not asked for).
struct SampleFiles {
  std::string image_png, radiance_tiff, electrons_tiff, l1_json;
  std::map<std::string, std::string> labels;  // label output key → path
  std::vector<std::string> All() const;
};

struct SampleResult {
  std::size_t index = 0;
  bool skipped = false;  // resumed: outputs already present
  RenderStats stats;
  float max_radiance = 0;
  SampleFiles files;
};

struct JobRunResult {
  std::vector<SampleResult> samples;
  double build_seconds = 0;  // meshes and BVHs
  std::size_t total_faces = 0;
};

// Label maps a job writes, by output key (see RenderedFrame::labels).
std::vector<std::string> LabelOutputKeys(const RenderJob& job);
// The output paths of one sample.
SampleFiles SampleOutputFiles(const RenderJob& job,
                              const std::string& output_dir,
                              std::size_t index);

// Builds every body mesh first (so bad input fails before anything is written), then renders.
JobRunResult RunRenderJob(const RenderJob& job, const JobRunOptions& options);

}  // namespace celestim
