// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A display and a camera that show what passes through them on a RunMonitor (the operator
// console), for runs that drive the devices themselves (calibration): every pattern shown and
// every frame grabbed, the camera's read-back once a second, and pause / stop between grabs.
// They forward to devices they do not own.

#include <stdexcept>

#include "camera_drivers/camera.h"
#include "display/display.h"
#include "hil/run_monitor.h"

namespace celestim {

// Thrown by a monitored device when the operator stopped the run (nothing is saved after it).
class StoppedByOperator : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class MonitoredDisplay final : public Display {
 public:
  MonitoredDisplay(Display& inner, RunMonitor& monitor) : inner_(inner), monitor_(monitor) {}
  int width_px() const override { return inner_.width_px(); }
  int height_px() const override { return inner_.height_px(); }
  int bit_depth() const override { return inner_.bit_depth(); }
  double refresh_hz() const override { return inner_.refresh_hz(); }
  std::string Describe() const override { return inner_.Describe(); }
  void SetPresentation(const PresentationOptions& options) override {
    inner_.SetPresentation(options);
  }
  const PresentationOptions& presentation() const override { return inner_.presentation(); }
  PresentTiming Show(const cv::Mat& image, std::uint32_t frame_id) override;
  bool Hold(double seconds) override { return inner_.Hold(seconds); }
  cv::Mat LastFrame() const override { return inner_.LastFrame(); }
  void Close() override { inner_.Close(); }

  // The latest pattern shown while the monitor wanted images (shared, not copied).
  const cv::Mat& last_shown() const { return last_shown_; }

 private:
  Display& inner_;
  RunMonitor& monitor_;
  cv::Mat last_shown_;
};

class MonitoredCamera final : public Camera {
 public:
  MonitoredCamera(Camera& inner, RunMonitor& monitor, const MonitoredDisplay* display)
      : inner_(inner), monitor_(monitor), display_(display) {}
  CameraInfo info() const override { return inner_.info(); }
  AppliedCameraSettings Configure(const CameraSettings& s) override { return inner_.Configure(s); }
  AppliedCameraSettings applied() const override { return inner_.applied(); }
  std::vector<CameraFeature> Features() const override { return inner_.Features(); }
  void Start() override { inner_.Start(); }
  void Stop() override { inner_.Stop(); }
  bool streaming() const override { return inner_.streaming(); }
  void SoftwareTrigger() override { inner_.SoftwareTrigger(); }
  // Waits while the run is paused; throws StoppedByOperator once it is stopped.
  Frame Grab(double timeout_s) override;
  StreamStatistics statistics() const override { return inner_.statistics(); }
  std::optional<double> TemperatureC() const override { return inner_.TemperatureC(); }
  bool Reconnect(double timeout_s) override { return inner_.Reconnect(timeout_s); }

 private:
  Camera& inner_;
  RunMonitor& monitor_;
  const MonitoredDisplay* display_;
  std::size_t grabs_ = 0;
  double last_camera_s_ = -1e300;
};

// What the console shows of a camera (ImagePath::CameraStatus has the same fields).
nlohmann::json CameraStatusJson(const Camera& camera);

}  // namespace celestim
