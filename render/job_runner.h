// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Renders every sample of a job into an output directory:
//   DIR/img/NNNNNN.png        image, bit_depth bits, radiance / radiance_full_scale
//   DIR/radiance/NNNNNN.tiff  float32 radiance, W m⁻² sr⁻¹ (when outputs.radiance_tiff)
//   DIR/electrons/NNNNNN.tiff float32 electrons (when outputs.electrons_tiff)
//   DIR/labels/KEY/NNNNNN.png|tiff  each label map asked for (integer maps PNG, float TIFF)
//   DIR/l1/NNNNNN.json        the L1 record (when "l1" is asked)
//   DIR/manifest.jsonl        one line per complete sample of the folder with every file
//                             (core/sample_layout.h), rewritten at the end, also when the run
//                             stops early (interrupt, --max-samples, an error)
//   DIR/render_run.json       the fingerprint of the scene, geometry and bodies
// NNNNNN is the 0-based sample index (SampleName). Every file is written atomically. With
// `resume`, a sample whose outputs all exist is skipped, so an interrupted run continues where it
// stopped; resuming over the output of another scene is refused, and temporaries left by a
// killed run are removed.

#include <atomic>
#include <map>
#include <string>
#include <vector>

#include "core/render_job.h"
#include "core/sample_layout.h"
#include "render/renderer.h"

namespace celestim {

struct JobRunOptions {
  std::string output_dir;
  bool resume = false;   // skip samples whose outputs already exist
  int num_threads = 0;   // 0: every core
  bool progress = true;  // progress bar on standard error
  // Samples [first_sample, end_sample) of the geometry (end clipped to its size).
  std::size_t first_sample = 0;
  std::size_t end_sample = static_cast<std::size_t>(-1);
  std::size_t max_samples = 0;  // render at most this many (0: no limit); present ones not counted
  // Checked between samples: when it becomes true the run stops, with the manifest written.
  const std::atomic<bool>* stop = nullptr;
};

struct SampleResult {
  std::size_t index = 0;
  bool skipped = false;  // resumed: outputs already present
  RenderStats stats;
  float max_radiance = 0;
  SampleFiles files;
};

struct JobRunResult {
  std::vector<SampleResult> samples;  // those of the range that were rendered or present
  bool stopped = false;               // by `stop` or max_samples before the range's end
  double build_seconds = 0;           // meshes and BVHs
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
