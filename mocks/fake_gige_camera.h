// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// A GigE Vision camera that serves our own images over the real protocol (GVCP control, GVSP
// stream) on a loopback address, so that the Aravis backend is tested end to end against a real
// protocol peer: libaravis' ArvGvFakeCamera, run in this process, with a fill callback.
//
// Its GenICam description (Aravis' arv-fake-camera.xml): sensor 2048 x 2048, Width/Height/
// OffsetX/OffsetY in steps of 1, PixelFormat Mono8 / Mono16 (plus Bayer and RGB8, not used),
// ExposureTimeAbs 10 ... 1e7 us (an integer register: the applied value is whole microseconds),
// GainRaw 0 ... 10, AcquisitionFrameRate up to 1000 Hz (an integer frame period in us),
// TriggerMode / TriggerSource (Line0, Software). It ignores binning in the payload and does not
// resend lost packets. Frame ids run 16 bits wide and skip 0 (65535 is followed by 1).
//
// Each fake needs an address of its own: two fakes on one address both start and answer each
// other's traffic. The address must be one of this host's (tests add 127.0.0.x to the loopback
// interface of a private network namespace). The fake never sends to anything but the
// controller that opened it, and it answers discovery only.
//
// Thread safety: the fill function runs on the fake's own thread, one frame at a time.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "camera_drivers/camera.h"

namespace celestim {

// What the fake is asked to produce for one frame.
struct FakeFrameRequest {
  std::uint64_t frame_id = 0;  // the GigE Vision block id the frame is sent with
  double exposure_s = 0;
  int gain_raw = 0;
  PixelFormat pixel_format = PixelFormat::kMono8;
  cv::Rect roi;  // sensor pixels
};

// Fills `image` (CV_8UC1 for Mono8, CV_16UC1 for Mono16, roi size, already allocated over the
// outgoing buffer) for `request`.
using FakeFillFunction = std::function<void(const FakeFrameRequest& request, cv::Mat& image)>;

// The default pattern, a function of frame id and sensor position only (so that a grabbed
// frame can be compared pixel for pixel with what the fake sent for its id, and a wrong ROI
// offset shows): value(x, y) = (x * 7 + y * 13 + frame_id * 101) mod 2^bits, bits = 8 or 16,
// x and y in sensor pixels.
void FillTestPattern(const FakeFrameRequest& request, cv::Mat& image);
cv::Mat TestPattern(std::uint64_t frame_id, PixelFormat format, const cv::Rect& roi);

// Serves the images of `paths` in turn (frame id modulo their number), cropped to the ROI
// (sensor pixels outside an image are 0) and scaled to the pixel format's depth (an 8-bit image
// is shifted up into Mono16, a 16-bit one down into Mono8). Reads every image first: throws
// InputError naming a file that cannot be read or is not single-channel 8/16 bit.
FakeFillFunction ServeImages(const std::vector<std::string>& paths);

struct FakeGigeOptions {
  std::string address = "127.0.0.1";  // IPv4 address (or interface name) to listen on
  std::string serial = "CELESTIM01";  // shorter than 16 characters
  FakeFillFunction fill = FillTestPattern;
  // Fraction of GVSP packets dropped on purpose (incomplete-frame tests); 0 sends everything.
  double lost_packet_ratio = 0;
  // How often the fake looks for a software trigger, Hz: a triggered frame starts at the next
  // tick. Aravis' fake looks 25 times a second, so a trigger waited 20 ms on average (a real
  // camera starts the exposure within microseconds); at 200 Hz it waits 2.5 ms. Faster polling
  // costs more CPU than it saves (1000 Hz: 25 ms more CPU per frame on the HIL bench).
  double trigger_poll_hz = 200;
};

class FakeGigeCamera {
 public:
  // Starts listening. Throws InputError naming the address when it cannot (not an address of
  // this host, port 3956 taken).
  explicit FakeGigeCamera(FakeGigeOptions options);
  ~FakeGigeCamera();
  FakeGigeCamera(const FakeGigeCamera&) = delete;
  FakeGigeCamera& operator=(const FakeGigeCamera&) = delete;

  const std::string& address() const { return options_.address; }
  // Frames produced so far.
  std::uint64_t frames_served() const { return frames_served_; }

  struct Context;  // the Aravis objects and the callback's view of them

 private:
  FakeGigeOptions options_;
  std::atomic<std::uint64_t> frames_served_{0};
  std::unique_ptr<Context> context_;
};

}  // namespace celestim
