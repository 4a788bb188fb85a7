// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The V4L2 backend against the userspace fake of the ioctl contract (mocks/fake_v4l2_device.h),
// and against real /dev/video* devices when there are any.

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <cerrno>
#include <chrono>
#include <opencv2/imgcodecs.hpp>

#include "camera_drivers/v4l2_camera.h"
#include "core/errors.h"
#include "mocks/fake_v4l2_device.h"

namespace celestim {
namespace {

using Clock = std::chrono::steady_clock;

std::unique_ptr<Camera> Open(const std::shared_ptr<FakeV4l2Device>& device, int buffers = 4) {
  CameraOpenOptions options;
  options.v4l2_system = device;
  options.buffer_count = buffers;
  return OpenV4l2Camera("/dev/video0", options.v4l2_system, options);
}

std::shared_ptr<FakeV4l2Device> Device(std::vector<std::uint32_t> formats,
                                       std::vector<std::uint32_t> refused = {}) {
  FakeV4l2Options options;
  options.formats = std::move(formats);
  options.refused_formats = std::move(refused);
  return std::make_shared<FakeV4l2Device>(options);
}

double MaxDifference(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

TEST(V4l2Negotiation, PrefersNativeMonochrome) {
  auto device = Device({V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_GREY});
  auto camera = Open(device);
  EXPECT_EQ(device->fourcc(), V4L2_PIX_FMT_GREY);
  EXPECT_EQ(camera->applied().pixel_format, PixelFormat::kMono8);
  EXPECT_EQ(camera->applied().roi, cv::Rect(0, 0, 64, 48));
  camera->Start();
  const Frame frame = camera->Grab(1.0);
  ASSERT_EQ(frame.status, GrabStatus::kComplete) << frame.detail;
  EXPECT_EQ(MaxDifference(frame.image, FakeV4l2Luma(0, {64, 48}, 8)), 0);
}

TEST(V4l2Negotiation, FallsBackWhenTheDriverAnswersWithAnotherFormat) {
  // Y16 is listed but S_FMT answers with GREY: the backend must notice and take GREY.
  auto device = Device({V4L2_PIX_FMT_Y16, V4L2_PIX_FMT_GREY}, {V4L2_PIX_FMT_Y16});
  auto camera = Open(device);
  EXPECT_EQ(device->fourcc(), V4L2_PIX_FMT_GREY);
  EXPECT_EQ(camera->applied().pixel_format, PixelFormat::kMono8);
  CameraSettings deep;
  deep.pixel_format = PixelFormat::kMono16;
  try {
    camera->Configure(deep);
    FAIL() << "Mono16 was accepted from a device that refuses Y16";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("device offers: Y16, GREY"), std::string::npos) << message;
    EXPECT_NE(message.find("tried: Y16"), std::string::npos) << message;
  }
}

TEST(V4l2Negotiation, DeepFormatsArriveAsSixteenBitValues) {
  const std::pair<std::uint32_t, int> cases[] = {
      {V4L2_PIX_FMT_Y10, 10}, {V4L2_PIX_FMT_Y12, 12}, {V4L2_PIX_FMT_Y16, 16}};
  for (const auto& [fourcc, bits] : cases) {
    auto device = Device({V4L2_PIX_FMT_YUYV, fourcc});
    auto camera = Open(device);
    EXPECT_EQ(device->fourcc(), fourcc);
    EXPECT_EQ(PixelFormatBits(camera->applied().pixel_format), bits);
    camera->Start();
    camera->Grab(1.0);
    const Frame frame = camera->Grab(1.0);
    ASSERT_EQ(frame.status, GrabStatus::kComplete) << frame.detail;
    EXPECT_EQ(frame.frame_id, 1u);
    EXPECT_EQ(MaxDifference(frame.image, FakeV4l2Luma(1, {64, 48}, bits)), 0) << bits;
  }
}

TEST(V4l2Negotiation, WebcamYuyvBecomesItsLuma) {
  auto device = Device({V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV});
  auto camera = Open(device);
  EXPECT_EQ(device->fourcc(), V4L2_PIX_FMT_YUYV);
  camera->Start();
  const Frame frame = camera->Grab(1.0);
  ASSERT_EQ(frame.status, GrabStatus::kComplete);
  ASSERT_EQ(frame.image.type(), CV_8UC1);
  EXPECT_EQ(MaxDifference(frame.image, FakeV4l2Luma(0, {64, 48}, 8)), 0);
}

TEST(V4l2Negotiation, WebcamMjpegIsDecodedToGray) {
  FakeV4l2Options options;
  options.formats = {V4L2_PIX_FMT_MJPEG};
  options.frame_source = [](std::uint32_t sequence, std::uint32_t, cv::Size size) {
    // A smooth image (JPEG's 8x8 blocks keep it within a few DN at quality 100).
    cv::Mat gray(size, CV_8UC1);
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) gray.at<std::uint8_t>(y, x) = 40 + x + y + sequence;
    }
    std::vector<std::uint8_t> bytes;
    cv::imencode(".jpg", gray, bytes, {cv::IMWRITE_JPEG_QUALITY, 100});
    return bytes;
  };
  auto device = std::make_shared<FakeV4l2Device>(options);
  auto camera = Open(device);
  camera->Start();
  const Frame frame = camera->Grab(1.0);
  ASSERT_EQ(frame.status, GrabStatus::kComplete) << frame.detail;
  cv::Mat expected(48, 64, CV_8UC1);
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) expected.at<std::uint8_t>(y, x) = 40 + x + y;
  }
  EXPECT_LE(MaxDifference(frame.image, expected), 2);
}

TEST(V4l2Negotiation, NoUsableFormatNamesWhatTheDeviceOffers) {
  auto device = Device({V4L2_PIX_FMT_RGB24});
  try {
    Open(device);
    FAIL() << "opened a device offering only RGB3";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("device offers: RGB3"), std::string::npos)
        << error.what();
  }
  EXPECT_EQ(device->open_descriptors(), 0);
}

TEST(V4l2Capabilities, NeedCaptureAndStreaming) {
  FakeV4l2Options options;
  options.streaming = false;
  auto device = std::make_shared<FakeV4l2Device>(options);
  try {
    Open(device);
    FAIL() << "opened a device without streaming I/O";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("STREAMING"), std::string::npos) << error.what();
  }
}

TEST(V4l2Streaming, BuffersAreRequeuedInTheOrderTheyCameOut) {
  auto device = Device({V4L2_PIX_FMT_GREY});
  auto camera = Open(device, /*buffers=*/4);
  camera->Start();
  for (std::uint32_t i = 0; i < 10; ++i) {
    const Frame frame = camera->Grab(1.0);
    ASSERT_EQ(frame.status, GrabStatus::kComplete);
    EXPECT_EQ(frame.frame_id, i);
    EXPECT_EQ(MaxDifference(frame.image, FakeV4l2Luma(i, {64, 48}, 8)), 0);
  }
  const std::vector<std::uint32_t> ring = {0, 1, 2, 3, 0, 1, 2, 3, 0, 1};
  EXPECT_EQ(device->dequeued(), ring);
  EXPECT_EQ(device->requeued(), ring);
  EXPECT_TRUE(device->protocol_errors().empty()) << device->protocol_errors().front();
  EXPECT_EQ(device->mapped_buffers(), 4);
  camera->Stop();
  EXPECT_EQ(device->mapped_buffers(), 0);
  EXPECT_FALSE(device->streaming());
  camera.reset();
  EXPECT_EQ(device->open_descriptors(), 0);
}

TEST(V4l2Streaming, EintrAndEagainAreRetried) {
  auto device = Device({V4L2_PIX_FMT_GREY});
  auto camera = Open(device);
  camera->Start();
  device->FailNextPolls(EINTR, 3);
  device->FailNextDequeues(EAGAIN, 2);
  const Frame frame = camera->Grab(1.0);
  EXPECT_EQ(frame.status, GrabStatus::kComplete) << frame.detail;
  EXPECT_EQ(frame.frame_id, 0u);
  EXPECT_EQ(device->failed_polls(), 3);
  EXPECT_EQ(device->failed_dequeues(), 2);
  EXPECT_EQ(camera->statistics().completed, 1u);
}

TEST(V4l2Streaming, UnplugMidStreamIsADisconnect) {
  auto device = Device({V4L2_PIX_FMT_GREY});
  auto camera = Open(device);
  camera->Start();
  device->UnplugAfterFrames(3);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(camera->Grab(1.0).status, GrabStatus::kComplete);
  const auto start = Clock::now();
  const Frame frame = camera->Grab(1.0);
  EXPECT_EQ(frame.status, GrabStatus::kDisconnected);
  EXPECT_NE(frame.detail.find("unplugged"), std::string::npos) << frame.detail;
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 0.1);
  EXPECT_EQ(camera->Grab(1.0).status, GrabStatus::kDisconnected);
  camera.reset();  // unmaps and closes without touching the gone device
  EXPECT_EQ(device->mapped_buffers(), 0);
  EXPECT_EQ(device->open_descriptors(), 0);
  EXPECT_TRUE(device->protocol_errors().empty());
}

TEST(V4l2Streaming, NoFrameIsATimeout) {
  auto device = Device({V4L2_PIX_FMT_GREY});
  auto camera = Open(device);
  camera->Start();
  device->Pause(true);
  const auto start = Clock::now();
  const Frame frame = camera->Grab(0.05);
  const double waited_s = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_EQ(frame.status, GrabStatus::kTimeout);
  EXPECT_GE(waited_s, 0.045);
  EXPECT_LT(waited_s, 0.5);
}

TEST(V4l2Controls, ExposureInHundredMicrosecondUnitsAndLimits) {
  auto device = Device({V4L2_PIX_FMT_GREY});
  auto camera = Open(device);
  CameraSettings settings;
  settings.exposure_s = 0.01234;  // 123.4 units of 100 us
  settings.gain = 17;
  const AppliedCameraSettings applied = camera->Configure(settings);
  EXPECT_EQ(device->exposure(), 123);
  EXPECT_DOUBLE_EQ(applied.exposure_s, 0.0123);
  EXPECT_EQ(applied.gain, 17);
  settings = {};
  settings.exposure_s = -0.001;
  try {
    camera->Configure(settings);
    FAIL() << "a negative exposure was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("[0.0001, 1] s"), std::string::npos) << error.what();
  }
  settings = {};
  settings.roi = cv::Rect(8, 0, 32, 32);
  try {
    camera->Configure(settings);
    FAIL() << "an ROI offset was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("one of 64x48"), std::string::npos) << error.what();
  }
}

TEST(V4l2RealDevice, StreamsWhenADeviceIsPresent) {
  const std::shared_ptr<V4l2System> system = LibV4l2System();
  const std::vector<CameraInfo> cameras = ListV4l2Cameras(*system);
  if (cameras.empty()) GTEST_SKIP() << "no V4L2 capture device (/dev/video*) on this machine";
  const std::string& id = cameras.front().id;  // "v4l2:/dev/videoN"
  auto camera = OpenV4l2Camera(id.substr(id.find(':') + 1), system, {});
  camera->Start();
  const Frame frame = camera->Grab(5.0);
  EXPECT_EQ(frame.status, GrabStatus::kComplete) << frame.detail;
  EXPECT_EQ(frame.image.size(), camera->applied().roi.size());
}

}  // namespace
}  // namespace celestim
