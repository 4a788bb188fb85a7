// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The Aravis backend end to end against the fake GigE Vision camera (mocks/fake_gige_camera.h)
// over the real protocol on loopback: every complete frame must equal, pixel for pixel, the test
// pattern the fake served for that frame id; settings are read back as the fake applied them.

#include <gtest/gtest.h>

#include <cstdlib>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>

#include "camera_drivers/aravis_camera.h"
#include "core/errors.h"
#include "mocks/fake_gige_camera.h"
#include "private_network.h"

namespace celestim {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

bool Equal(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

// What the fake was last asked for, seen from its own thread.
struct FakeRequests {
  std::mutex mutex;
  FakeFrameRequest last;
  FakeFillFunction Recorder() {
    return [this](const FakeFrameRequest& request, cv::Mat& image) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        last = request;
      }
      FillTestPattern(request, image);
    };
  }
  FakeFrameRequest Last() {
    std::lock_guard<std::mutex> lock(mutex);
    return last;
  }
};

struct GrabCase {
  const char* name;
  PixelFormat format;
  cv::Rect roi;
  int frames;  // complete frames to compare
  double frame_rate_hz;
  const char* address;
};

class FakeGigeGrab : public ::testing::TestWithParam<GrabCase> {};

TEST_P(FakeGigeGrab, EveryCompleteFrameIsWhatTheFakeServedForItsId) {
  const GrabCase& c = GetParam();
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS(c.address);
  FakeRequests requests;
  FakeGigeOptions fake_options;
  fake_options.address = c.address;
  fake_options.fill = requests.Recorder();
  FakeGigeCamera fake(fake_options);
  std::unique_ptr<Camera> camera = OpenAravisCamera(c.address, {});
  EXPECT_EQ(camera->info().transport, "GigE Vision");
  EXPECT_EQ(camera->info().serial, fake_options.serial);

  CameraSettings settings;
  settings.pixel_format = c.format;
  settings.roi = c.roi;
  settings.exposure_s = 1234.4e-6;  // the fake keeps whole microseconds
  settings.gain = 3;
  settings.frame_rate_hz = c.frame_rate_hz;
  const AppliedCameraSettings applied = camera->Configure(settings);
  EXPECT_EQ(applied.roi, c.roi);
  EXPECT_EQ(applied.pixel_format, c.format);
  EXPECT_EQ(applied.sensor_size, cv::Size(2048, 2048));
  EXPECT_DOUBLE_EQ(applied.exposure_s * 1e6, 1234.0);
  EXPECT_EQ(applied.gain, 3);
  EXPECT_EQ(applied.gain_unit, "raw");
  EXPECT_NEAR(applied.frame_rate_hz, c.frame_rate_hz, 1e-6 * c.frame_rate_hz);

  camera->Start();
  // The expected frame is drawn into one buffer (allocating 2 MB a frame would take cycles from
  // the receive thread on a loaded machine).
  cv::Mat expected(c.roi.size(), c.format == PixelFormat::kMono8 ? CV_8UC1 : CV_16UC1);
  FakeFrameRequest served;
  served.pixel_format = c.format;
  served.roi = c.roi;
  int complete = 0;
  int incomplete = 0;
  int mismatched = 0;
  std::uint64_t previous_id = 0;
  int id_regressions = 0;
  const int max_grabs = c.frames * 4;
  for (int grab = 0; grab < max_grabs && complete < c.frames; ++grab) {
    const Frame frame = camera->Grab(/*timeout_s=*/2.0);
    ASSERT_NE(frame.status, GrabStatus::kDisconnected) << frame.detail;
    ASSERT_NE(frame.status, GrabStatus::kTimeout) << frame.detail;
    if (frame.status == GrabStatus::kIncomplete) {
      ++incomplete;
      continue;
    }
    ++complete;
    served.frame_id = frame.frame_id;
    FillTestPattern(served, expected);
    if (!SameBytes(frame.image, expected)) ++mismatched;
    // Ids grow by one per frame, 16 bits wide with 0 skipped (65535 -> 1).
    if (previous_id != 0 && frame.frame_id <= previous_id && previous_id < 65000) ++id_regressions;
    previous_id = frame.frame_id;
    EXPECT_GT(frame.host_timestamp_s, 0);
  }
  camera->Stop();
  // What the fake filled its last frame with: the values the camera reported as applied.
  const FakeFrameRequest last = requests.Last();
  EXPECT_EQ(last.roi, c.roi);
  EXPECT_DOUBLE_EQ(last.exposure_s, applied.exposure_s);
  EXPECT_EQ(last.gain_raw, 3);
  EXPECT_EQ(last.pixel_format, c.format);

  EXPECT_EQ(complete, c.frames) << incomplete << " incomplete of " << complete + incomplete;
  EXPECT_EQ(mismatched, 0) << "of " << complete << " complete frames";
  EXPECT_EQ(id_regressions, 0);
  const StreamStatistics statistics = camera->statistics();
  EXPECT_EQ(statistics.completed, static_cast<std::uint64_t>(complete));
  EXPECT_EQ(statistics.incomplete, static_cast<std::uint64_t>(incomplete));
  RecordProperty("complete", complete);
  RecordProperty("incomplete", incomplete);
  std::printf(
      "%s: %d complete frames equal to the served pattern, %d incomplete, %llu missing "
      "packets\n",
      c.name,
      complete,
      incomplete,
      static_cast<unsigned long long>(statistics.missing_packets));
}

// 500 frames at 1024^2; at 2048^2 fewer by default (each frame is 4 or 8 MB through loopback and
// both sides run on the test machine's cores), to keep the suite fast.
// CELESTIM_GIGE_2048_FRAMES=500 runs the full count there too.
int Frames2048() {
  const char* value = std::getenv("CELESTIM_GIGE_2048_FRAMES");
  return value != nullptr && std::atoi(value) > 0 ? std::atoi(value) : 20;
}

INSTANTIATE_TEST_SUITE_P(Loopback,
                         FakeGigeGrab,
                         ::testing::Values(GrabCase{"Mono8_1024",
                                                    PixelFormat::kMono8,
                                                    cv::Rect(512, 256, 1024, 1024),
                                                    500,
                                                    200.0,
                                                    "127.0.0.11"},
                                           GrabCase{"Mono16_1024",
                                                    PixelFormat::kMono16,
                                                    cv::Rect(300, 700, 1024, 1024),
                                                    500,
                                                    125.0,
                                                    "127.0.0.12"},
                                           GrabCase{"Mono8_2048",
                                                    PixelFormat::kMono8,
                                                    cv::Rect(0, 0, 2048, 2048),
                                                    Frames2048(),
                                                    50.0,
                                                    "127.0.0.13"},
                                           GrabCase{"Mono16_2048",
                                                    PixelFormat::kMono16,
                                                    cv::Rect(0, 0, 2048, 2048),
                                                    Frames2048(),
                                                    25.0,
                                                    "127.0.0.14"}),
                         [](const ::testing::TestParamInfo<GrabCase>& info) {
                           return std::string(info.param.name);
                         });

class FakeGige : public ::testing::Test {
 protected:
  void Open(const std::string& address, double lost_packet_ratio = 0) {
    address_ = address;
    FakeGigeOptions options;
    options.address = address;
    options.lost_packet_ratio = lost_packet_ratio;
    fake_ = std::make_unique<FakeGigeCamera>(options);
    camera_ = OpenAravisCamera(address, {});
  }
  std::string address_;
  std::unique_ptr<FakeGigeCamera> fake_;
  std::unique_ptr<Camera> camera_;
};

TEST_F(FakeGige, NegativeExposureIsRejectedWithTheLimits) {
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS("127.0.0.21");
  Open("127.0.0.21");
  const AppliedCameraSettings before = camera_->applied();
  CameraSettings settings;
  settings.exposure_s = -0.001;
  settings.roi = cv::Rect(0, 0, 256, 256);  // valid, but nothing is applied when one value fails
  try {
    camera_->Configure(settings);
    FAIL() << "a negative exposure was accepted";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("exposure_s = -0.001"), std::string::npos) << message;
    EXPECT_NE(message.find("[1e-05, 10] s"), std::string::npos) << message;
    EXPECT_NE(message.find("ExposureTimeAbs [10, 1e+07] us"), std::string::npos) << message;
  }
  EXPECT_EQ(camera_->applied().roi, before.roi);
  EXPECT_EQ(camera_->Configure({}).roi, before.roi);  // read back from the camera
}

TEST_F(FakeGige, RoiOutsideTheSensorIsRejectedWithTheLimits) {
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS("127.0.0.22");
  Open("127.0.0.22");
  CameraSettings settings;
  settings.roi = cv::Rect(1800, 0, 512, 512);
  try {
    camera_->Configure(settings);
    FAIL() << "an ROI past the sensor edge was accepted";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("x=1800"), std::string::npos) << message;
    EXPECT_NE(message.find("2048x2048"), std::string::npos) << message;
    EXPECT_NE(message.find("x + width <= 2048"), std::string::npos) << message;
  }
  settings.roi = cv::Rect(-4, 0, 64, 64);
  EXPECT_THROW(camera_->Configure(settings), InputError);
  CameraSettings gain;
  gain.gain = 11;  // GainRaw 0 ... 10
  try {
    camera_->Configure(gain);
    FAIL() << "gain 11 was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("[0, 10] (GainRaw)"), std::string::npos)
        << error.what();
  }
}

TEST_F(FakeGige, TooShortATimeoutIsATimeout) {
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS("127.0.0.23");
  Open("127.0.0.23");
  CameraSettings settings;
  settings.roi = cv::Rect(0, 0, 128, 128);
  settings.frame_rate_hz = 2;  // a frame every 500 ms: no backlog even on a loaded machine
  camera_->Configure(settings);
  camera_->Start();
  // Just after a frame that was not queued: on a loaded machine the first grabs can find frames
  // already waiting, so grab until one had to be waited for (most of a period).
  for (int attempt = 0;; ++attempt) {
    ASSERT_LT(attempt, 8) << "every frame was already queued";
    const auto grab_start = Clock::now();
    ASSERT_EQ(camera_->Grab(3.0).status, GrabStatus::kComplete);
    if (Seconds(grab_start) > 0.25) break;
  }
  const auto start = Clock::now();
  const Frame frame = camera_->Grab(0.005);  // ... the next one is ~500 ms away
  const double waited_s = Seconds(start);
  EXPECT_EQ(frame.status, GrabStatus::kTimeout) << frame.detail;
  EXPECT_TRUE(frame.image.empty());
  EXPECT_GE(waited_s, 0.005);
  EXPECT_LT(waited_s, 0.4);  // the timeout plus scheduling delays (a loaded CI machine), < 500 ms
  EXPECT_EQ(camera_->statistics().timeouts, 1u);
  // The camera is still there: the next frame comes.
  EXPECT_EQ(camera_->Grab(3.0).status, GrabStatus::kComplete);
}

TEST_F(FakeGige, LostPacketsMakeIncompleteFramesAndAreCounted) {
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS("127.0.0.24");
  Open("127.0.0.24", /*lost_packet_ratio=*/0.04);
  CameraSettings settings;
  settings.roi = cv::Rect(0, 0, 512, 256);  // 15 data packets of 8960 bytes a frame
  settings.frame_rate_hz = 100;
  camera_->Configure(settings);
  camera_->Start();
  int complete = 0;
  int incomplete = 0;
  int mismatched = 0;
  for (int i = 0; i < 60; ++i) {
    const Frame frame = camera_->Grab(2.0);
    ASSERT_TRUE(frame.status == GrabStatus::kComplete || frame.status == GrabStatus::kIncomplete)
        << GrabStatusName(frame.status) << ": " << frame.detail;
    if (frame.status == GrabStatus::kIncomplete) {
      ++incomplete;
      EXPECT_FALSE(frame.detail.empty());
      EXPECT_EQ(frame.image.size(), cv::Size(512, 256));
      continue;
    }
    ++complete;
    if (!Equal(frame.image, TestPattern(frame.frame_id, PixelFormat::kMono8, *settings.roi))) {
      ++mismatched;
    }
  }
  // 17 packets a frame, each lost with p = 0.04: a frame is whole with p = 0.96^17 = 0.50.
  EXPECT_GT(incomplete, 5);
  EXPECT_GT(complete, 5);
  EXPECT_EQ(mismatched, 0);
  const StreamStatistics statistics = camera_->statistics();
  EXPECT_GT(statistics.missing_packets, 0u);
  EXPECT_EQ(statistics.incomplete, static_cast<std::uint64_t>(incomplete));
}

TEST_F(FakeGige, SoftwareTriggerMakesOneFrame) {
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS("127.0.0.25");
  Open("127.0.0.25");
  CameraSettings settings;
  settings.roi = cv::Rect(0, 0, 64, 64);
  settings.trigger = TriggerSettings{TriggerMode::kSoftware, "Line0", true};
  const AppliedCameraSettings applied = camera_->Configure(settings);
  EXPECT_EQ(applied.trigger.mode, TriggerMode::kSoftware);
  EXPECT_THROW(camera_->SoftwareTrigger(), InputError);  // not streaming yet
  camera_->Start();
  EXPECT_EQ(camera_->Grab(0.3).status, GrabStatus::kTimeout);
  camera_->SoftwareTrigger();
  EXPECT_EQ(camera_->Grab(2.0).status, GrabStatus::kComplete);
  CameraSettings free_run;
  free_run.trigger = TriggerSettings{};
  EXPECT_EQ(camera_->Configure(free_run).trigger.mode, TriggerMode::kFreeRun);
  CameraSettings line;
  line.trigger = TriggerSettings{TriggerMode::kHardware, "Line7", true};
  EXPECT_THROW(camera_->Configure(line), InputError);
}

TEST_F(FakeGige, FeaturesListTheCamerasRanges) {
  CELESTIM_REQUIRE_LOOPBACK_ADDRESS("127.0.0.26");
  Open("127.0.0.26");
  bool exposure = false;
  bool pixel_format = false;
  for (const CameraFeature& feature : camera_->Features()) {
    if (feature.name == "ExposureTimeAbs") {
      exposure = true;
      EXPECT_EQ(feature.type, "float");
      ASSERT_TRUE(feature.min && feature.max);
      EXPECT_EQ(*feature.min, 10.0);
      EXPECT_EQ(*feature.max, 1e7);
    }
    if (feature.name == "PixelFormat") {
      pixel_format = true;
      EXPECT_EQ(feature.type, "enumeration");
      EXPECT_EQ(feature.value, "Mono8");
      EXPECT_NE(std::find(feature.choices.begin(), feature.choices.end(), "Mono16"),
                feature.choices.end());
    }
  }
  EXPECT_TRUE(exposure);
  EXPECT_TRUE(pixel_format);
}

// Malformed ids are refused by the device registry (tests/hil/device_registry_test.cpp).
TEST(AravisBackend, RejectsAnEmptyDeviceAndSilentAddresses) {
  EXPECT_THROW(OpenAravisCamera("", {}), InputError);
  if (!testing::PrivateNetworkProblem().empty()) {
    CELESTIM_SKIP_UNLESS_REQUIRED("CELESTIM_REQUIRE_GIGE", testing::PrivateNetworkProblem());
  }
  const auto start = Clock::now();
  try {
    OpenAravisCamera("127.0.0.99", {});
    FAIL() << "opened a camera where none listens";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("no GigE Vision camera answers"), std::string::npos)
        << error.what();
  }
  EXPECT_LT(Seconds(start), 1.0);
}

}  // namespace
}  // namespace celestim
