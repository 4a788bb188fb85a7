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

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "calibration/calibration_file.h"
#include "hil/open_loop.h"
#include "hil_test_scene.h"
#include "killed_run.h"

// After Eigen (through the headers above): httplib.h includes <resolv.h>, whose `_res` macro
// breaks Eigen's parameter names.
#include <httplib.h>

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

// The calibrated mock bench after its screen tilted by a further 1.5°: the start-up checks pass
// (they see the bench through its calibration), no grab shows a readable marker, and the run stops
// after ten drops saying the bench may have moved and to run `celestim calibrate check`.
TEST(MockBench, AMovedBenchStopsAfterTenDropsSayingItMayHaveMoved) {
  testing::TempDir dir("moved-bench");
  RenderJob job = testing::ApproachJob(kBenchCameraPx, 30);
  job.scene.camera =
      CameraModel::FromFocalLength(kBenchCameraPx, kBenchCameraPx, 50.7e-3, kBenchPixelUm * 1e-6);
  std::ofstream(dir / "optics.json") << testing::DefectiveBenchOptics().dump(2);
  const nlohmann::json bench = {
      {"display",
       {{"type", "mock"},
        {"frame_markers", {{"corner", "top_left"}, {"cell_px", 6}, {"margin_px", 24}}}}},
      {"camera", {{"type", "mock"}, {"optics", "optics.json"}}},
      {"calibration", "calibration"},
      {"verification", {{"grabs_per_show", 1}, {"shows", 1}}}};
  std::ofstream(dir / "bench.json") << bench.dump(2);
  testing::CalibrateWithCli(dir.path());
  nlohmann::json moved = testing::DefectiveBenchOptics();
  moved["misalignment"]["tilt_x_deg"] = 1.7;
  std::ofstream(dir / "optics.json") << moved.dump(2);
  Bench moved_bench = BuildBench(LoadBenchConfig((dir / "bench.json").string()), job);
  OpenLoopOptions options;
  options.output_dir = (dir / "dataset").string();
  options.progress = false;
  const OpenLoopResult result = RunOpenLoop(moved_bench, job, options);
  EXPECT_EQ(result.written, 0u);
  EXPECT_EQ(result.dropped, 10u);
  EXPECT_NE(result.stopped_because.find("10 frames in a row dropped"), std::string::npos)
      << result.stopped_because;
  EXPECT_NE(result.stopped_because.find("The bench may have moved"), std::string::npos)
      << result.stopped_because;
  EXPECT_NE(result.stopped_because.find("celestim calibrate check"), std::string::npos)
      << result.stopped_because;
  EXPECT_EQ(result.drops.at("no_marker"), 10u);

  // `calibrate check` with the console: it starts paused, shows its patterns and grabs once
  // resumed with the token, finds the bench moved (exit 3) and leaves last_check.json, which
  // every later console of this bench shows.
  const fs::path port_file = dir / "console.port";
  const pid_t check = testing::Spawn({CELESTIM_BINARY,
                                      "--no-progress",
                                      "-q",
                                      "calibrate",
                                      "check",
                                      (dir / "calibration").string(),
                                      "--bench",
                                      (dir / "bench.json").string(),
                                      "--console",
                                      "127.0.0.1:0",
                                      "--console-paused",
                                      "--console-port-file",
                                      port_file.string()});
  const auto [port, token] = testing::ReadPortFile(port_file);
  ASSERT_GT(port, 0) << "the console did not start";
  httplib::Client console("127.0.0.1", port);
  const auto state = [&] { return nlohmann::json::parse(console.Get("/api/state")->body); };
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(state()["kind"], "calibrate check");
  EXPECT_EQ(state()["state"], "paused");
  EXPECT_EQ(state()["progress"]["published"], 0) << "no grab while paused";
  EXPECT_TRUE(state()["calibration"]["geometric_residuals_png"].is_string());
  EXPECT_EQ(console.Get("/image/residuals.png")->status, 200);
  ASSERT_EQ(console
                .Post("/api/control",
                      {{"X-Celestim-Token", token}},
                      R"({"action": "resume"})",
                      "application/json")
                ->status,
            200);
  std::size_t grabs_seen = 0;
  while (auto res = console.Get("/api/state")) {
    grabs_seen = nlohmann::json::parse(res->body)["progress"]["published"];
    if (grabs_seen > 0) break;
  }
  EXPECT_GT(grabs_seen, 0u);
  EXPECT_EQ(testing::Wait(check), 3) << "the bench moved";
  const nlohmann::json status = CalibrationStatus((dir / "calibration").string());
  EXPECT_EQ(status["last_check"]["passed"], false);
  EXPECT_GT(status["last_check"]["rms_px"].get<double>(), 0.1);
}

}  // namespace
}  // namespace celestim
