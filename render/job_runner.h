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
#include <functional>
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
  // Called after each sample rendered or found present, with (samples done, samples of the range).
  std::function<void(std::size_t done, std::size_t total)> on_sample = nullptr;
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

// A frame's sensor and image outputs as the job writes them: the electrons (empty without a
// sensor) and the digital image of img/NNNNNN.png. A line-scan frame's rows each have the
// detector line's pixel solid angles. `with_digital` false leaves `digital` empty.
struct DevelopedFrame {
  cv::Mat electrons;
  cv::Mat digital;
};
DevelopedFrame DevelopFrame(const SceneDesc& scene,
                            const cv::Mat& radiance,
                            bool with_digital = true);

// The L1 record as written to l1/NNNNNN.json: the frame's record with its sample index.
nlohmann::json L1RecordOfSample(const nlohmann::json& l1, std::size_t index);

// Builds every body mesh first (so bad input fails before anything is written), then renders.
JobRunResult RunRenderJob(const RenderJob& job, const JobRunOptions& options);

}  // namespace celestim
