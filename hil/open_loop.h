// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The open-loop run (`celestim hil run`): every pose set of a scene list is rendered, taken
// through the bench path and saved as a dataset sample (hil/dataset_sink.h). Three stages run
// at once — render (worker thread), bench (the calling thread: a GLFW display wants the main
// thread), save (worker thread) — with `pipeline_depth` frames in flight, so the next frame
// renders while the current one is displayed and grabbed. Resumable: samples already in the
// dataset are skipped.

#include <atomic>
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/render_job.h"
#include "hil/bench.h"
#include "hil/run_monitor.h"

namespace celestim {

// The scene list of `--scenes`: a trajectory CSV (poses for the bench's scene, `job`) or a
// folder with scene.json, geometry.json and body*.json (its own scene, native or CORTO files).
// Returns the job to run: the scene and bodies with one geometry sample per pose set.
//
// CSV: a header line naming the columns, in any order; '#' lines are comments.
//   camera_x_m camera_y_m camera_z_m camera_qw camera_qx camera_qy camera_qz
//   body_x_m … body_qz (one body) or body0_x_m … body0_qz, body1_… (several)
//   sun_dx sun_dy sun_dz (direction towards the Sun) or sun_x_m sun_y_m sun_z_m (position)
// Or a scenario folder in celestim's or CORTO's layout (core/render_job.h FindScenarioFiles), its
// CORTO lengths in Blender units of `corto_unit_m` metres.
// Throws InputError naming the file, line and column.
RenderJob LoadScenes(const std::string& path,
                     const RenderJob& bench_job,
                     double corto_unit_m = 1.0);
GeometryDesc LoadTrajectoryCsv(const std::string& path, std::size_t num_bodies);
std::string TrajectoryCsv(const GeometryDesc& geometry);  // the same format, for tools and tests

struct OpenLoopOptions {
  std::string output_dir;
  bool progress = true;
  bool labels = true;  // L1 (and the scene's L2 maps) with each sample
  // Stop after this many new samples (0: all); for tests of resumption and for bounded runs.
  std::size_t max_new_samples = 0;
  // Stop when this many frames in a row are dropped (0: never): a bench that drops every frame
  // has moved or is set up wrong, and retrying each pose only hides it.
  std::size_t max_consecutive_drops = 10;
  // Checked before each frame is rendered (an interrupt): the frames in flight are finished and
  // saved, the manifest and timing.json written, and the run ends with `interrupted` set.
  const std::atomic<bool>* stop = nullptr;
  // Where the run shows itself and takes pause / resume / stop (the operator console); may be
  // null. A stop from it ends the run as `stop` does.
  RunMonitor* monitor = nullptr;
};

struct OpenLoopResult {
  std::size_t written = 0;
  std::size_t skipped = 0;  // present from an earlier run
  std::size_t dropped = 0;  // given up by the retry policy (absent: a rerun retries them)
  // Why each drop happened, by kind ("no_marker", "other_frame", "camera_fault"); also in
  // timing.json as "drops".
  std::map<std::string, std::size_t> drops;
  // Non-empty when the run stopped at max_consecutive_drops: what it saw and what to do.
  std::string stopped_because;
  // Stopped by `stop` or the monitor's control before every sample was done: the dataset is
  // consistent and the same command resumes it.
  bool interrupted = false;
  nlohmann::json timing;  // RunTiming::ToJson(), also written to DATASET/timing.json
  std::string table;      // RunTiming::Table()
};

OpenLoopResult RunOpenLoop(Bench& bench, const RenderJob& job, const OpenLoopOptions& options);

}  // namespace celestim
