// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// A bench camera that vanishes and comes back mid-run: the GigE Vision camera is a process
// (celestim-fake-gige) killed with SIGKILL and started again, five times, while `hil run`'s open
// loop grabs through Aravis. The run reopens the camera each time and completes: every sample is
// either in the dataset, equal to what an undisturbed camera gives, or counted as dropped.
//
// Runs in the private network namespace of this test program (private_network.h).

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>

#include "camera_drivers/camera.h"
#include "core/image_io.h"
#include "core/sample_layout.h"
#include "hil/bench.h"
#include "hil/device_registry.h"
#include "hil/open_loop.h"
#include "hil/stages.h"
#include "hil_test_scene.h"
#include "mocks/mock_display.h"
#include "tests/camera_drivers/fake_gige_process.h"
#include "tests/camera_drivers/private_network.h"

namespace celestim {
namespace {
namespace fs = std::filesystem;

std::unique_ptr<Camera> OpenTriggered(const std::string& id) {
  std::unique_ptr<Camera> camera = OpenCamera(id);
  CameraSettings settings;
  settings.pixel_format = PixelFormat::kMono8;
  settings.roi = cv::Rect(0, 0, 128, 96);  // the served image's size
  TriggerSettings trigger;
  trigger.mode = TriggerMode::kSoftware;
  settings.trigger = trigger;
  camera->Configure(settings);
  return camera;
}

TEST(CameraReconnect, AKilledAndRestartedCameraIsReopenedFiveTimesAndTheRunCompletes) {
  const char* const kAddress = "127.0.0.44";
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS(kAddress);
  testing::TempDir dir("reconnect");
  // The fake serves this one image for every frame, so that each kept sample can be checked.
  fs::create_directories(dir / "images");
  cv::Mat served(96, 128, CV_8UC1);
  cv::randu(served, 0, 256);
  WritePng((dir / "images" / "frame.png").string(), served);
  testing::FakeGigeProcess fake;
  const std::string id = std::string("aravis:") + kAddress;
  // Triggered frames start on the fake's 25 Hz ticks, as a slow camera's would: the run then
  // mostly waits and leaves the cores to the tests running beside it.
  ASSERT_EQ(
      fake.Start(kAddress, "RECONNECT", (dir / "images").string(), {"--trigger-poll-hz", "25"}),
      "");

  // 10-25 ms a frame on the paced fake, mostly waiting: 12-30 s, at least twice what the five
  // outages need (about 6 s), with little CPU.
  constexpr std::size_t kPoses = 1200;
  const RenderJob job = testing::ApproachJob(32, kPoses);
  Bench bench;
  bench.render = MakeJobRenderStage(job, 1);
  MockDisplayOptions screen;
  screen.width_px = 64;
  screen.height_px = 64;
  auto display = std::make_unique<MockDisplay>(screen);
  RetryPolicy retry;
  retry.verify_markers = false;  // the fake does not look at the display
  retry.grab_timeout_s = 1.0;
  retry.reconnect_timeout_s = 20;
  auto warp = MakePlacementWarp({32, 32}, *display, cv::Matx33d::eye());
  bench.path = MakeDisplayCameraPath(
      std::move(display), OpenTriggered(id), std::move(warp), retry, false, [id] {
        return OpenTriggered(id);
      });

  // Five outages of 0.3 s, one every 0.6 s, while the run goes on.
  std::atomic<bool> done{false};
  std::atomic<int> outages{0};
  std::string restart_problem;
  std::thread killer([&] {
    for (int i = 0; i < 5 && !done; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(600));
      fake.Kill();
      ++outages;
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      const std::string problem = fake.Start(kAddress, "RECONNECT", (dir / "images").string());
      if (!problem.empty()) restart_problem = problem;
    }
  });
  OpenLoopOptions options;
  options.output_dir = (dir / "dataset").string();
  options.progress = false;
  options.max_consecutive_drops = 0;
  OpenLoopResult result = RunOpenLoop(bench, job, options);
  done = true;
  killer.join();
  ASSERT_EQ(restart_problem, "");
  ASSERT_EQ(outages.load(), 5) << "the run ended before the fifth outage: make it longer";
  EXPECT_EQ(result.timing["reconnects"], 5) << result.timing.dump(2);
  EXPECT_GE(result.timing["camera_faults"].get<int>(), 5);
  // Every sample is written or counted as dropped, and the dataset holds exactly the written.
  const std::vector<ManifestSample> kept = ReadManifest(options.output_dir);
  EXPECT_EQ(result.written + result.dropped, kPoses);
  EXPECT_EQ(kept.size(), result.written);
  for (const ManifestSample& sample : kept) {
    EXPECT_EQ(cv::norm(ReadImage(sample.Image()), served, cv::NORM_INF), 0.0) << sample.sample;
  }
  std::printf("5 outages: %zu written, %zu dropped, %s camera faults\n",
              result.written,
              result.dropped,
              result.timing["camera_faults"].dump().c_str());
}

}  // namespace
}  // namespace celestim
