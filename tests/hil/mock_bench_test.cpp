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

constexpr int kCameraPx = 384;
constexpr double kPixelUm = 48.0;  // 384 px × 48 µm: the 1024 × 18 µm sensor's 18.4 mm side

// The bench: a 640² screen of 99.2 µm (TinyV3RSE's field at 1.45 screen px per camera px) behind
// a 180 mm collimator, with every defect on.
nlohmann::json OpticsJson() {
  return {{"screen", {{"width_px", 640}, {"height_px", 640}, {"pixel_pitch_um", 99.2}}},
          {"collimator",
           {{"focal_length_mm", 180},
            {"k1", 0.004},
            {"defocus_sigma_px", 0.4},
            {"vignetting_cos_power", 4}}},
          {"misalignment",
           {{"tilt_x_deg", 0.2}, {"tilt_y_deg", -0.15}, {"roll_deg", 0.4}, {"decentre_x_mm", 0.1}}},
          {"camera",
           {{"width_px", kCameraPx},
            {"height_px", kCameraPx},
            {"pixel_size_um", kPixelUm},
            {"focal_length_mm", 50.7},
            {"distortion", {{"k1", -0.06}, {"k2", 0.01}}}}},
          {"sensor",
           {{"exposure_s", 0.5e-3},
            {"gain_dn_per_e", 0.25},
            {"bit_depth", 12},
            {"dark_offset_dn", 40},
            {"dark_noise_e", 5},
            {"prnu_percent", 0.5},
            {"camera_seed", 7}}}};
}

TEST(MockBench, KilledAndRestartedRunMatchesDirectRenders) {
  testing::TempDir dir("mock-bench");
  const std::size_t kPoses = 200;
  RenderJob job = testing::ApproachJob(kCameraPx, kPoses);
  // The mission camera the renders are made for: the ideal pinhole of the bench camera.
  job.scene.camera = CameraModel::FromFocalLength(kCameraPx, kCameraPx, 50.7e-3, kPixelUm * 1e-6);
  std::ofstream(dir / "optics.json") << OpticsJson().dump(2);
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
