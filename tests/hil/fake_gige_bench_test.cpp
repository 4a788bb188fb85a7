// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The open loop through the real GLFW display (under Xvfb: scripts/with-display) and a fake
// GigE Vision camera grabbed by the Aravis backend over loopback: the fake serves the synthetic
// optics' view of what the X server shows.
//
// GlfwUnderXvfb... is the mock bench's acceptance run on these devices: the bench (every
// optical defect on) is calibrated by `celestim calibrate --bench` through Xvfb and the fake
// camera, then `celestim hil run` over 200 poses is killed once 100 samples are in and
// restarted; every sample must be complete, its labels the renderer's and its image within
// SSIM 0.95 of the direct render. MockDisplayThroughAravis... takes the fake GigE path without
// an X server, on ideal optics whose homography is known.
//
// The test program runs in a private network namespace (private_network.h) where the fake has
// an address of its own, and so do the celestim processes it starts; without root it skips.
// Without a display it skips, unless CELESTIM_REQUIRE_DISPLAY is set (CI), where it fails.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "hil/bench.h"
#include "hil/open_loop.h"
#include "hil_test_scene.h"
#include "killed_run.h"
#include "mocks/mock_camera.h"
#include "mocks/synthetic_optics.h"
#include "render/job_runner.h"
#include "tests/camera_drivers/private_network.h"
#include "tests/support/xvfb_server.h"
#include "validation/metrics.h"

namespace celestim {
namespace {
namespace fs = std::filesystem;

constexpr int kScreenPx = testing::kBenchScreenPx;
constexpr int kCameraPx = testing::kBenchCameraPx;
constexpr std::size_t kPoses = 12;

nlohmann::json OpticsJson(double exposure_s) {
  return {{"screen",
           {{"width_px", kScreenPx},
            {"height_px", kScreenPx},
            {"pixel_pitch_um", 99.2},
            {"gamma", 1.0},
            {"black_luminance_cd_m2", 0.0}}},
          {"collimator",
           {{"focal_length_mm", 180}, {"defocus_sigma_px", 0.4}, {"vignetting_cos_power", 0}}},
          {"camera",
           {{"width_px", kCameraPx},
            {"height_px", kCameraPx},
            {"pixel_size_um", 48.0},
            {"focal_length_mm", 50.7}}},
          {"sensor",
           {{"exposure_s", exposure_s},
            {"gain_dn_per_e", 0.01},
            {"full_well_e", 100000},
            {"bit_depth", 8},
            {"dark_noise_e", 2},
            {"camera_seed", 3}}}};
}

// The exposure at which a white screen gives `target_dn` at the image centre (Mono8): the
// signal is linear in the exposure below saturation.
double ExposureForWhite(const SyntheticOpticsOptions& optics, double target_dn) {
  MockDisplay display(optics.screen);
  MockCamera camera(display, optics);
  camera.Start();
  display.Show(cv::Mat(optics.screen.height_px, optics.screen.width_px, CV_8UC1, cv::Scalar(255)),
               1);
  double exposure_s = 1e-3;
  for (int attempt = 0; attempt < 8; ++attempt) {
    CameraSettings settings;
    settings.pixel_format = PixelFormat::kMono8;
    settings.exposure_s = exposure_s;
    camera.Configure(settings);
    const cv::Mat frame = camera.Grab(1).image;
    const cv::Rect centre(kCameraPx / 2 - 16, kCameraPx / 2 - 16, 32, 32);
    const double centre_dn = cv::mean(frame(centre))[0];
    if (centre_dn < 200) return exposure_s * target_dn / std::max(centre_dn, 1.0);
    exposure_s /= 8;  // saturated: try shorter
  }
  ADD_FAILURE() << "a white screen saturates the camera at every exposure tried";
  return exposure_s;
}

// Camera pixel from screen pixel: the optics' ground truth, fitted as a homography (exact here:
// no distortion, misalignment or decentre).
nlohmann::json CameraFromScreen(const SyntheticOpticsOptions& optics) {
  const SyntheticOptics truth(optics);
  std::vector<cv::Point2d> screen, camera;
  for (int y = 0; y <= kScreenPx; y += 64) {
    for (int x = 0; x <= kScreenPx; x += 64) {
      const auto c = truth.ScreenToCamera({x, y});
      if (!c) continue;
      screen.emplace_back(x, y);
      camera.emplace_back(c->x(), c->y());
    }
  }
  const cv::Mat h = cv::findHomography(screen, camera, 0);
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    rows.push_back({h.at<double>(r, 0), h.at<double>(r, 1), h.at<double>(r, 2)});
  }
  return rows;
}

const nlohmann::json kMarkers = {{"corner", "top_left"}, {"cell_px", 6}, {"margin_px", 24}};

TEST(FakeGigeBench, GlfwUnderXvfbCalibratedKilledAndRestartedRunMatchesDirectRenders) {
  const char* const kAddress = "127.0.0.41";
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS(kAddress);
  if (std::getenv("DISPLAY") == nullptr) {
    if (std::getenv("CELESTIM_REQUIRE_DISPLAY") != nullptr) {
      FAIL() << "CELESTIM_REQUIRE_DISPLAY set but DISPLAY is not";
    }
    GTEST_SKIP() << "no DISPLAY (run under scripts/with-display)";
  }
  // An X server of its own: the camera sees the root window, and a window of a test running
  // beside this one on a shared server would cover the bench's (every frame's marker lost).
  // This process and the celestim commands it starts use it through DISPLAY.
  testing::XvfbServer xvfb("1920x1080x24");
  ASSERT_FALSE(xvfb.display().empty()) << "cannot start a private Xvfb";
  ::setenv("DISPLAY", xvfb.display().c_str(), 1);
  testing::TempDir dir("fake-gige-glfw");
  const std::size_t kRunPoses = 200;
  RenderJob job = testing::ApproachJob(kCameraPx, kRunPoses);
  job.scene.camera = CameraModel::FromFocalLength(kCameraPx, kCameraPx, 50.7e-3, 48e-6);
  // The mock bench's optics (tests/hil/mock_bench_test.cpp), sensed in Mono16.
  std::ofstream(dir / "optics.json") << testing::DefectiveBenchOptics().dump(2);
  const nlohmann::json bench = {{"scene", {{"scene", "scene.json"}, {"bodies", {"body.json"}}}},
                                {"display",
                                 {{"type", "glfw"},
                                  {"fullscreen", false},
                                  {"window_size_px", {kScreenPx, kScreenPx}},
                                  {"frame_markers", kMarkers}}},
                                {"camera",
                                 {{"type", "fake-gige"},
                                  {"optics", "optics.json"},
                                  {"address", kAddress},
                                  {"exposure_s", 0.5e-3},
                                  {"pixel_format", "Mono16"}}},
                                {"calibration", "calibration"},
                                {"output", {{"bit_depth", 8}}}};
  std::ofstream(dir / "bench.json") << bench.dump(2);
  // Whether this machine's X server can be opened at all (else skip, or fail in CI).
  try {
    OpenGlfwDisplay(LoadBenchConfig((dir / "bench.json").string()).display_options)->Close();
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.find("display") == std::string::npos ||
        std::getenv("CELESTIM_REQUIRE_DISPLAY") != nullptr) {
      FAIL() << what;
    }
    GTEST_SKIP() << "no usable display: " << what;
  }
  testing::CalibrateWithCli(dir.path());
  const std::string reference = testing::WriteSceneAndReference(job, dir.path());
  const fs::path dataset = dir / "dataset";
  testing::RunKilledAndRestarted(dir.path(), dataset, 100, kRunPoses);
  testing::ExpectSamplesMatchReference(
      dataset, reference, kRunPoses, 0.95, 150, (dir / "mosaic.png").string());
  const nlohmann::json timing = ParseJsonFile((dataset / "timing.json").string());
  std::printf("restarted run: %.1f Hz end to end, %s mismatched\n",
              timing["end_to_end_hz"].get<double>(),
              timing["mismatched"].dump().c_str());
  if (const char* keep = std::getenv("CELESTIM_HIL_KEEP")) {
    fs::copy_file(dir / "mosaic.png",
                  std::string(keep) + "-fake-gige-glfw.png",
                  fs::copy_options::overwrite_existing);
  }
}

// The fake GigE Vision path without an X server: the mock display, the fake and Aravis, on ideal
// optics (linear screen, no distortion or misalignment) whose homography is known.
TEST(FakeGigeBench, MockDisplayThroughAravisMatchesDirectRenders) {
  const char* const kAddress = "127.0.0.42";
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS(kAddress);
  testing::TempDir dir("fake-gige-mock");
  RenderJob job = testing::ApproachJob(kCameraPx, kPoses);
  job.scene.camera = CameraModel::FromFocalLength(kCameraPx, kCameraPx, 50.7e-3, 48e-6);
  const SyntheticOpticsOptions probe = ParseSyntheticOptics(OpticsJson(1e-3).dump(), "optics");
  const double exposure_s = ExposureForWhite(probe, 235.0);
  std::ofstream(dir / "optics.json") << OpticsJson(exposure_s).dump(2);
  const nlohmann::json bench_json = {
      {"scene", {{"scene", "scene.json"}, {"bodies", {"body.json"}}}},
      {"display", {{"type", "mock"}, {"frame_markers", kMarkers}}},
      {"camera",
       {{"type", "fake-gige"},
        {"optics", "optics.json"},
        {"address", kAddress},
        {"exposure_s", exposure_s},
        {"pixel_format", "Mono8"}}},
      {"calibration", {{"camera_from_screen", CameraFromScreen(probe)}}},
      {"output", {{"bit_depth", 8}}}};
  std::ofstream(dir / "bench.json") << bench_json.dump(2);
  const std::string reference = testing::WriteSceneAndReference(job, dir.path());

  const BenchConfig config = LoadBenchConfig((dir / "bench.json").string());
  Bench bench = BuildBench(config, LoadBenchScene(config));
  EXPECT_NE(bench.Describe().find(std::string("aravis:") + kAddress), std::string::npos)
      << bench.Describe();
  OpenLoopOptions options;
  options.output_dir = (dir / "dataset").string();
  options.progress = false;
  const OpenLoopResult result = RunOpenLoop(bench, job, options);
  std::printf("%s", result.table.c_str());
  EXPECT_EQ(result.written, kPoses);
  EXPECT_EQ(result.dropped, 0u);
  EXPECT_EQ(result.timing["mismatched"], 0);
  testing::ExpectSamplesMatchReference(
      options.output_dir, reference, kPoses, 0.95, kPoses / 2, (dir / "mosaic.png").string());
}

}  // namespace
}  // namespace celestim
