// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// The bench camera: one interface for GigE Vision / USB3 Vision cameras (Aravis), V4L2 devices
// and the mocks (mocks/mock_camera.h), so that calibration and the HIL runner do not care which.
//
// Units: exposure in seconds, frame rate in Hz, times in seconds. Host timestamps are seconds of
// std::chrono::steady_clock (CLOCK_MONOTONIC, the clock of display/display.h PresentTiming).
// Images are CV_8UC1 (Mono8) or CV_16UC1 (every deeper format, unpacked: a Mono12 pixel holds
// 0 … 4095 in the low bits). ROIs are in sensor pixels after binning.
//
// Configure() applies what it is given and returns what the camera actually applied (cameras
// round exposure, ROI offsets and sizes to their increments): callers must use the returned
// values, not the requested ones. A value outside the camera's limits is rejected with an
// InputError that names the feature, the value and the limits; nothing is applied then.
//
// Thread safety: one thread per Camera object.
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace celestim {

// A camera that failed in a way that is not the caller's fault (a register write not
// acknowledged, a stream that cannot be created). Bad requested values are InputError instead.
class CameraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class PixelFormat {
  kMono8,
  kMono10,        // 16 bits per pixel, value in the low 10 bits
  kMono10Packed,  // GigE Vision packing: 3 bytes per 2 pixels
  kMono12,
  kMono12Packed,
  kMono16,
};
// GenICam names ("Mono8", "Mono12Packed", ...). ParsePixelFormat throws InputError naming the
// value and the accepted names.
std::string_view PixelFormatName(PixelFormat format);
PixelFormat ParsePixelFormat(std::string_view name);
// Significant bits of a pixel (8, 10, 12 or 16).
int PixelFormatBits(PixelFormat format);

enum class TriggerMode {
  kFreeRun,
  kSoftware,  // an exposure per SoftwareTrigger()
  kHardware,  // an exposure per edge on TriggerSettings::line
};

struct TriggerSettings {
  TriggerMode mode = TriggerMode::kFreeRun;
  std::string line = "Line0";  // for kHardware
  bool rising_edge = true;
};

// What to change; fields left empty are left as the camera has them.
struct CameraSettings {
  std::optional<cv::Rect> roi;
  std::optional<int> binning;  // same horizontally and vertically
  std::optional<PixelFormat> pixel_format;
  std::optional<double> exposure_s;
  // In the camera's gain unit (AppliedCameraSettings::gain_unit): dB for SFNC `Gain`, raw
  // counts for cameras that only offer `GainRaw`.
  std::optional<double> gain;
  std::optional<double> black_level;  // camera units (DN of the native depth)
  std::optional<double> frame_rate_hz;
  std::optional<TriggerSettings> trigger;
};

struct AppliedCameraSettings {
  cv::Size sensor_size;  // full sensor, pixels before binning
  cv::Rect roi;
  int binning = 1;
  PixelFormat pixel_format = PixelFormat::kMono8;
  double exposure_s = 0;
  double gain = 0;
  std::string gain_unit;  // "dB", "raw", ... ("" when the camera has no gain)
  double black_level = 0;
  double frame_rate_hz = 0;  // 0 when the camera does not say
  TriggerSettings trigger;
};

// A feature as `celestim camera info` prints it.
struct CameraFeature {
  std::string name;  // the camera's own name (e.g. ExposureTimeAbs)
  std::string type;  // "float", "integer", "enumeration", "boolean", "string", "command"
  std::string value;
  std::string unit;
  std::optional<double> min;
  std::optional<double> max;
  std::optional<double> increment;
  std::vector<std::string> choices;  // enumerations
  bool writable = false;
};

struct CameraInfo {
  std::string backend;  // "aravis", "v4l2", "mock"
  // The id `OpenCamera` takes: "aravis:127.0.0.2", "aravis:<vendor>-<serial>", "v4l2:/dev/video0".
  std::string id;
  std::string transport;  // "GigE Vision", "USB3 Vision", "V4L2", "mock"
  std::string vendor;
  std::string model;
  std::string serial;
  std::string address;  // IP address or device path
};

enum class GrabStatus {
  kComplete,
  kIncomplete,    // data missing (lost packets, truncated buffer): image holds what arrived
  kTimeout,       // nothing within the timeout
  kDisconnected,  // the camera went away (unplugged, process gone, ENODEV)
};
std::string_view GrabStatusName(GrabStatus status);

struct Frame {
  cv::Mat image;  // CV_8UC1 or CV_16UC1 of roi size; empty on kTimeout / kDisconnected
  GrabStatus status = GrabStatus::kTimeout;
  std::uint64_t frame_id = 0;     // the camera's block / sequence id
  double device_timestamp_s = 0;  // camera clock (NaN when the camera has none)
  double host_timestamp_s = 0;    // steady_clock when the driver received the frame
  std::string detail;             // why a frame is incomplete or missing
};

struct StreamStatistics {
  std::uint64_t completed = 0;
  std::uint64_t incomplete = 0;
  std::uint64_t timeouts = 0;
  std::uint64_t missing_packets = 0;  // GigE Vision
  std::uint64_t resent_packets = 0;   // GigE Vision
  std::uint64_t underruns = 0;        // frames dropped for want of a free buffer
};

class Camera {
 public:
  virtual ~Camera() = default;
  virtual CameraInfo info() const = 0;
  // Applies `settings` (stopping and restarting acquisition when the camera requires it for
  // ROI / format changes) and returns what is applied now. Throws InputError for values outside
  // the camera's limits (the message has the limits).
  virtual AppliedCameraSettings Configure(const CameraSettings& settings) = 0;
  virtual AppliedCameraSettings applied() const = 0;
  virtual std::vector<CameraFeature> Features() const = 0;
  virtual void Start() = 0;
  virtual void Stop() = 0;
  virtual bool streaming() const = 0;
  // Throws InputError unless the trigger mode is kSoftware and the camera is streaming.
  virtual void SoftwareTrigger() = 0;
  // The next frame, waiting at most `timeout_s`. Never throws for camera faults: they are
  // statuses (kTimeout, kIncomplete, kDisconnected).
  virtual Frame Grab(double timeout_s) = 0;
  virtual StreamStatistics statistics() const = 0;
  // The sensor's or device's temperature where the camera reports one (SFNC DeviceTemperature),
  // for operators watching a run; never throws.
  virtual std::optional<double> TemperatureC() const { return std::nullopt; }
  // After Grab returned kDisconnected: waits up to `timeout_s` for the camera to answer again,
  // reopens it, applies the settings that were applied before and restarts acquisition if it
  // was streaming. Returns false when the camera did not come back in time (or, as here by
  // default, when the camera cannot reconnect at all).
  virtual bool Reconnect(double timeout_s) {
    static_cast<void>(timeout_s);
    return false;
  }
};

}  // namespace celestim
