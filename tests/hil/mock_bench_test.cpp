// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The open loop end to end on the mock bench: mock display → synthetic optics (collimator
// distortion, defocus, vignetting, misalignment, camera distortion, EMVA sensor noise) → mock
// camera, calibrated by `celestim calibrate --bench` (ChArUco + phase shift, photometric LUT and
// flat field), then `celestim hil run` over 200 poses of an approach, killed (SIGKILL) once 100
// samples are in and restarted. Every sample must be complete, none duplicated, none partial;
// images must match the direct renders (SSIM ≥ 0.95) and labels equal the renderer's.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "hil_test_scene.h"
#include "killed_run.h"

namespace celestim {
namespace {
namespace fs = std::filesystem;

using testing::kBenchCameraPx;
using testing::kBenchPixelUm;

TEST(MockBench, KilledAndRestartedRunMatchesDirectRenders) {
  testing::TempDir dir("mock-bench");
  const std::size_t kPoses = 200;
  RenderJob job = testing::ApproachJob(kBenchCameraPx, kPoses);
  // The mission camera the renders are made for: the ideal pinhole of the bench camera.
  job.scene.camera =
      CameraModel::FromFocalLength(kBenchCameraPx, kBenchCameraPx, 50.7e-3, kBenchPixelUm * 1e-6);
  std::ofstream(dir / "optics.json") << testing::DefectiveBenchOptics().dump(2);
  const nlohmann::json bench = {
      {"scene", {{"scene", "scene.json"}, {"bodies", {"body.json"}}}},
      {"display",
       {{"type", "mock"},
        {"frame_markers", {{"corner", "top_left"}, {"cell_px", 6}, {"margin_px", 24}}}}},
      {"camera", {{"type", "mock"}, {"optics", "optics.json"}}},
      {"calibration", "calibration"},
      {"output", {{"bit_depth", 8}}}};
  std::ofstream(dir / "bench.json") << bench.dump(2);
  testing::CalibrateWithCli(dir.path());
  const std::string reference = testing::WriteSceneAndReference(job, dir.path());
  const fs::path dataset = dir / "dataset";
  testing::RunKilledAndRestarted(dir.path(), dataset, 100, kPoses);
  testing::ExpectSamplesMatchReference(
      dataset, reference, kPoses, 0.95, 150, (dir / "mosaic.png").string());
  if (const char* keep = std::getenv("CELESTIM_HIL_KEEP")) {
    fs::copy_file(dir / "mosaic.png", keep, fs::copy_options::overwrite_existing);
  }
}

}  // namespace
}  // namespace celestim
