// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mocks/mock_camera.h"

#include <chrono>
#include <cmath>
#include <string>

#include "core/errors.h"

namespace celestim {
namespace {

constexpr double kMinExposureS = 10e-6;
constexpr double kMaxExposureS = 10.0;
constexpr double kMaxGainDb = 24.0;

double SteadyNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void Limit(bool ok, const std::string& feature, double value, const std::string& limits) {
  if (!ok) {
    throw InputError("mock camera: " + feature + " " + std::to_string(value) + " is outside " +
                     limits);
  }
}

}  // namespace

MockCamera::MockCamera(const MockDisplay& display, const SyntheticOpticsOptions& optics)
    : display_(display), optics_(optics) {
  const CameraModel& cam = optics_.camera();
  const EmvaSensorOptions& sensor = optics_.options().sensor;
  patterns_ = MakeSensorFixedPatterns({cam.width(), cam.height()}, sensor);
  base_gain_dn_per_e_ = sensor.gain_dn_per_e;
  applied_.sensor_size = {cam.width(), cam.height()};
  applied_.roi = {0, 0, cam.width(), cam.height()};
  applied_.binning = 1;
  switch (sensor.bit_depth) {
    case 8:
      applied_.pixel_format = PixelFormat::kMono8;
      break;
    case 10:
      applied_.pixel_format = PixelFormat::kMono10;
      break;
    case 16:
      applied_.pixel_format = PixelFormat::kMono16;
      break;
    default:
      applied_.pixel_format = PixelFormat::kMono12;
  }
  applied_.exposure_s = sensor.exposure_s;
  applied_.gain = 0;
  applied_.gain_unit = "dB";
  applied_.black_level = sensor.dark_offset_dn;
  applied_.frame_rate_hz = display.refresh_hz();
}

CameraInfo MockCamera::info() const {
  CameraInfo i;
  i.backend = "mock";
  i.id = "mock:" + optics_.options().camera_serial;
  i.transport = "mock";
  i.vendor = "celestim";
  i.model = "synthetic optics " + std::to_string(optics_.camera().width()) + "x" +
            std::to_string(optics_.camera().height());
  i.serial = optics_.options().camera_serial;
  i.address = "memory";
  return i;
}

AppliedCameraSettings MockCamera::Configure(const CameraSettings& settings) {
  AppliedCameraSettings next = applied_;
  const cv::Size sensor = applied_.sensor_size;
  if (settings.binning && *settings.binning != 1) {
    Limit(false, "binning", *settings.binning, "[1, 1]");
  }
  if (settings.roi) {
    cv::Rect r = *settings.roi;
    // Increments of 2, as many sensors have.
    r.x &= ~1;
    r.y &= ~1;
    r.width &= ~1;
    r.height &= ~1;
    if (r.width < 8 || r.height < 8 || r.x < 0 || r.y < 0 || r.x + r.width > sensor.width ||
        r.y + r.height > sensor.height) {
      throw InputError("mock camera: ROI " + std::to_string(settings.roi->x) + "," +
                       std::to_string(settings.roi->y) + " " + std::to_string(settings.roi->width) +
                       "x" + std::to_string(settings.roi->height) + " does not fit the " +
                       std::to_string(sensor.width) + "x" + std::to_string(sensor.height) +
                       " sensor (minimum 8x8)");
    }
    next.roi = r;
  }
  if (settings.pixel_format) next.pixel_format = *settings.pixel_format;
  if (settings.exposure_s) {
    const double e = *settings.exposure_s;
    Limit(std::isfinite(e) && e >= kMinExposureS && e <= kMaxExposureS,
          "exposure (s)",
          e,
          "[1e-05, 10] s");
    next.exposure_s = e;
  }
  if (settings.gain) {
    Limit(std::isfinite(*settings.gain) && *settings.gain >= 0 && *settings.gain <= kMaxGainDb,
          "gain (dB)",
          *settings.gain,
          "[0, 24] dB");
    next.gain = *settings.gain;
  }
  if (settings.black_level) {
    const double max_dn = (1 << PixelFormatBits(next.pixel_format)) - 1;
    Limit(std::isfinite(*settings.black_level) && *settings.black_level >= 0 &&
              *settings.black_level <= max_dn,
          "black level (DN)",
          *settings.black_level,
          "[0, " + std::to_string(max_dn) + "] DN");
    next.black_level = *settings.black_level;
  }
  if (settings.frame_rate_hz) {
    Limit(std::isfinite(*settings.frame_rate_hz) && *settings.frame_rate_hz > 0 &&
              *settings.frame_rate_hz <= 1000,
          "frame rate (Hz)",
          *settings.frame_rate_hz,
          "(0, 1000] Hz");
    next.frame_rate_hz = *settings.frame_rate_hz;
  }
  if (settings.trigger) {
    if (settings.trigger->mode == TriggerMode::kHardware) {
      throw InputError("mock camera: hardware trigger is not available (no trigger lines)");
    }
    next.trigger = *settings.trigger;
  }
  applied_ = next;
  return applied_;
}

std::vector<CameraFeature> MockCamera::Features() const {
  std::vector<CameraFeature> f;
  f.push_back({"ExposureTime",
               "float",
               std::to_string(applied_.exposure_s * 1e6),
               "us",
               kMinExposureS * 1e6,
               kMaxExposureS * 1e6,
               std::nullopt,
               {},
               true});
  f.push_back({"Gain",
               "float",
               std::to_string(applied_.gain),
               "dB",
               0.0,
               kMaxGainDb,
               std::nullopt,
               {},
               true});
  f.push_back({"BlackLevel",
               "float",
               std::to_string(applied_.black_level),
               "DN",
               0.0,
               std::nullopt,
               std::nullopt,
               {},
               true});
  f.push_back({"PixelFormat",
               "enumeration",
               std::string(PixelFormatName(applied_.pixel_format)),
               "",
               std::nullopt,
               std::nullopt,
               std::nullopt,
               {"Mono8", "Mono10", "Mono10Packed", "Mono12", "Mono12Packed", "Mono16"},
               true});
  f.push_back({"Width",
               "integer",
               std::to_string(applied_.roi.width),
               "px",
               8.0,
               static_cast<double>(applied_.sensor_size.width),
               2.0,
               {},
               true});
  f.push_back({"Height",
               "integer",
               std::to_string(applied_.roi.height),
               "px",
               8.0,
               static_cast<double>(applied_.sensor_size.height),
               2.0,
               {},
               true});
  return f;
}

void MockCamera::SoftwareTrigger() {
  if (applied_.trigger.mode != TriggerMode::kSoftware || !streaming_) {
    throw InputError("mock camera: software trigger needs trigger mode Software and a stream");
  }
  triggered_ = true;
}

EmvaSensorOptions MockCamera::SensorNow() const {
  EmvaSensorOptions s = optics_.options().sensor;
  s.exposure_s = applied_.exposure_s;
  s.bit_depth = PixelFormatBits(applied_.pixel_format);
  s.gain_dn_per_e = base_gain_dn_per_e_ * std::pow(10.0, applied_.gain / 20.0);
  s.dark_offset_dn = applied_.black_level;
  return s;
}

cv::Mat MockCamera::ExpectedPhotons() const {
  return optics_.Photons(display_.radiance(), display_.options().oversampling, applied_.exposure_s);
}

Frame MockCamera::Grab(double timeout_s) {
  Frame frame;
  if (!streaming_ || (applied_.trigger.mode == TriggerMode::kSoftware && !triggered_)) {
    frame.status = GrabStatus::kTimeout;
    frame.detail = streaming_ ? "no software trigger" : "not streaming";
    frame.host_timestamp_s = SteadyNowS();
    ++statistics_.timeouts;
    (void)timeout_s;  // simulated: nothing will arrive, so do not wait
    return frame;
  }
  triggered_ = false;
  const std::uint64_t id = next_frame_id_++;
  const cv::Mat photons = ExpectedPhotons();
  cv::Mat image = SensorFrame(photons, SensorNow(), optics_.options().noise, patterns_, id);
  frame.image = applied_.roi == cv::Rect(cv::Point(), applied_.sensor_size)
                    ? image
                    : image(applied_.roi).clone();
  frame.status = GrabStatus::kComplete;
  frame.frame_id = id;
  frame.device_timestamp_s = display_.now_s() + applied_.exposure_s;
  frame.host_timestamp_s = SteadyNowS();
  ++statistics_.completed;
  return frame;
}

}  // namespace celestim
