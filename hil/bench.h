// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// bench.json: which display, camera, calibration and noise model a HIL run uses (docs/hil.md has
// every field), and the bench built from it. Only the stages the bench needs are constructed:
// without a display there is no camera and the noise-only path is used; without a noise block
// no noise model is built; without markers no decoding is done.

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "camera_drivers/camera.h"
#include "core/render_job.h"
#include "display/display.h"
#include "hil/device_registry.h"
#include "hil/postproc_stage.h"
#include "hil/stages.h"
#include "mocks/mock_display.h"
#include "mocks/synthetic_optics.h"
#include "noise/noise_config.h"

namespace celestim {

struct BenchConfig {
  std::string source_file;
  // The scene and bodies rendered for each pose set; absent: the embedded demo scene.
  std::optional<RenderJobFiles> scene_files;
  // The rows of the device registry (hil/device_registry.h); null: none (the noise-only bench).
  const DisplayBackend* display = nullptr;
  DisplayOptions display_options;           // GLFW display (and the presentation of a mock one)
  MockDisplayOptions mock_display_options;  // mock display without synthetic optics
  const CameraBackend* camera = nullptr;
  std::string camera_id;                        // cameras opened by id: "aravis:127.0.0.2"
  std::string fake_gige_address = "127.0.0.1";  // fake-gige: the fake's loopback address
  std::optional<std::string> optics_file;       // mock / fake-gige: synthetic optics JSON
  std::optional<double> exposure_s;             // applied to the camera when given
  std::optional<std::string> pixel_format;      // e.g. "Mono12"
  bool software_trigger = true;                 // camera triggered once per grab when it can be
  // The calibration folder (calibration/calibration_file.h): pre-warp, LUT, photometric
  // correction of the grabs; checked against the bench's devices when the bench is built.
  std::optional<std::string> calibration_folder;
  // Or a plain homography, camera pixel from screen pixel (centres at +0.5), given inline;
  // neither: the camera is taken to see the screen pixel for pixel.
  std::optional<cv::Matx33d> camera_from_screen;
  std::optional<NoiseConfig> noise;
  // The S0 → S2 post-processing of each acquired image ("postproc"); absent: none.
  std::optional<PipelineOptions> postproc;
  RetryPolicy retry;
  int bit_depth = 8;        // of the saved / returned images
  int png_compression = 1;  // 0 … 9 (1: fast, the default for a bench run)
  std::uint64_t seed = 0;   // noise run seed
  int pipeline_depth = 2;   // frames in flight between render and save
  int render_threads = 0;   // 0: every core
};

// Reads bench.json (paths relative to its folder). Throws ConfigError naming file, field, value.
BenchConfig LoadBenchConfig(const std::string& path);
BenchConfig ParseBenchConfig(const nlohmann::json& json, const std::string& source_file);

// The scene of the bench: its files, or the demo scene.
RenderJob LoadBenchScene(const BenchConfig& config);

// The display and camera of a bench, opened and configured as a run uses them, without its
// calibration: what `celestim calibrate --bench bench.json` calibrates. A bench without a
// display has no devices (InputError).
struct OpenedBench {
  std::unique_ptr<Display> display;
  std::unique_ptr<Camera> camera;
  std::optional<SyntheticOpticsOptions> optics;  // mock / fake-gige
  // Turns a simulated camera's mount (mock, fake-gige) between calibration views; empty for a
  // real camera, which the operator turns.
  std::function<void(const MountAttitude&)> set_mount;
  // Opens the camera again, configured as here, after it went away; empty for simulated cameras.
  CameraReopener reopen_camera;
};
OpenedBench OpenBenchDevices(const BenchConfig& config);

struct Bench {
  std::unique_ptr<RenderStage> render;
  std::unique_ptr<ImagePath> path;
  std::unique_ptr<PostprocStage> postproc;  // when the config asks for it
  BenchConfig config;
  std::string Describe() const;
};

// Builds the stages. `rendered_size` is the render camera's image size. Throws InputError when a
// device cannot be opened or a component is not available in this build.
Bench BuildBench(const BenchConfig& config, const RenderJob& job);

}  // namespace celestim
