// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// A GigE Vision camera that dies mid-stream: the fake camera runs as a process of its own
// (celestim-fake-gige) and is killed with SIGKILL. Grab must say kDisconnected within its
// timeout, and the driver must reopen the camera when it comes back. Also built with
// AddressSanitizer (celestim_camera_drivers_asan_tests): no crash, no leak.

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "camera_drivers/aravis_camera.h"
#include "fake_gige_process.h"
#include "mocks/fake_gige_camera.h"
#include "private_network.h"

namespace celestim {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

const cv::Rect kRoi(64, 32, 256, 192);

CameraSettings StreamSettings() {
  CameraSettings settings;
  settings.roi = kRoi;
  settings.pixel_format = PixelFormat::kMono8;
  settings.frame_rate_hz = 50;
  return settings;
}

// Grabs until `count` complete frames, each checked against the served pattern.
void ExpectPatternFrames(Camera& camera, int count) {
  int complete = 0;
  for (int i = 0; i < count * 4 && complete < count; ++i) {
    const Frame frame = camera.Grab(2.0);
    ASSERT_NE(frame.status, GrabStatus::kDisconnected) << frame.detail;
    ASSERT_NE(frame.status, GrabStatus::kTimeout) << frame.detail;
    if (frame.status != GrabStatus::kComplete) continue;
    ++complete;
    const cv::Mat expected = TestPattern(frame.frame_id, PixelFormat::kMono8, kRoi);
    ASSERT_EQ(cv::norm(frame.image, expected, cv::NORM_INF), 0) << "frame " << frame.frame_id;
  }
  EXPECT_EQ(complete, count);
}

// Grabs after the kill until the buffered frames are out; returns the first non-frame and how
// long that Grab call took.
Frame GrabUntilGone(Camera& camera, double timeout_s, double& call_s) {
  Frame frame;
  for (int i = 0; i < 50; ++i) {
    const auto start = Clock::now();
    frame = camera.Grab(timeout_s);
    call_s = Seconds(start);
    if (frame.status != GrabStatus::kComplete && frame.status != GrabStatus::kIncomplete) break;
  }
  return frame;
}

TEST(GigeFault, CameraKilledMidStreamIsDisconnectedWithinTheTimeoutAndReconnects) {
  const std::string address = "127.0.0.41";
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS(address);
  testing::FakeGigeProcess process;
  ASSERT_EQ(process.Start(address, "KILL41"), "");
  std::unique_ptr<Camera> camera = OpenAravisCamera(address, {});
  camera->Configure(StreamSettings());
  camera->Start();
  ExpectPatternFrames(*camera, 10);

  process.Kill();
  const double timeout_s = 1.5;
  double call_s = 0;
  const Frame gone = GrabUntilGone(*camera, timeout_s, call_s);
  EXPECT_EQ(gone.status, GrabStatus::kDisconnected) << gone.detail;
  EXPECT_LE(call_s, timeout_s + 0.1);
  std::printf("kill detected by a Grab(%.1f s) call after %.3f s: %s\n",
              timeout_s,
              call_s,
              gone.detail.c_str());
  // Once gone, always gone (at once) until reconnected.
  const auto again = Clock::now();
  EXPECT_EQ(camera->Grab(timeout_s).status, GrabStatus::kDisconnected);
  EXPECT_LT(Seconds(again), 0.05);

  EXPECT_FALSE(camera->Reconnect(0.3));  // not back yet
  ASSERT_EQ(process.Start(address, "KILL41"), "");
  const auto reconnect = Clock::now();
  ASSERT_TRUE(camera->Reconnect(5.0));
  std::printf("reconnected in %.3f s\n", Seconds(reconnect));
  EXPECT_TRUE(camera->streaming());
  EXPECT_EQ(camera->applied().roi, kRoi);
  EXPECT_EQ(camera->applied().frame_rate_hz, 50);
  ExpectPatternFrames(*camera, 10);
}

TEST(GigeFault, ANewCameraObjectOpensWhenTheCameraReturns) {
  const std::string address = "127.0.0.42";
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS(address);
  testing::FakeGigeProcess process;
  ASSERT_EQ(process.Start(address, "KILL42"), "");
  std::unique_ptr<Camera> camera = OpenAravisCamera(address, {});
  camera->Configure(StreamSettings());
  camera->Start();
  ExpectPatternFrames(*camera, 5);
  process.Kill();
  double call_s = 0;
  EXPECT_EQ(GrabUntilGone(*camera, 1.0, call_s).status, GrabStatus::kDisconnected);
  ASSERT_EQ(process.Start(address, "KILL42"), "");
  camera.reset();  // the old handles let go of the camera that came back
  camera = OpenAravisCamera(address, {});
  camera->Configure(StreamSettings());
  camera->Start();
  ExpectPatternFrames(*camera, 5);
}

TEST(GigeFault, InProcessFakeDestroyedMidStream) {
  const std::string address = "127.0.0.43";
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS(address);
  FakeGigeOptions options;
  options.address = address;
  auto fake = std::make_unique<FakeGigeCamera>(options);
  std::unique_ptr<Camera> camera = OpenAravisCamera(address, {});
  camera->Configure(StreamSettings());
  camera->Start();
  ExpectPatternFrames(*camera, 5);
  fake.reset();
  double call_s = 0;
  EXPECT_EQ(GrabUntilGone(*camera, 1.0, call_s).status, GrabStatus::kDisconnected);
  EXPECT_LE(call_s, 1.1);
  fake = std::make_unique<FakeGigeCamera>(options);
  ASSERT_TRUE(camera->Reconnect(5.0));
  ExpectPatternFrames(*camera, 5);
}

}  // namespace
}  // namespace celestim
