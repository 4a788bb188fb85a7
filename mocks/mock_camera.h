// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A camera that looks at a MockDisplay through the synthetic optics of the bench
// (mocks/synthetic_optics.h): each Grab() images what the display shows now.
//
// Settings (camera_drivers/camera.h): full-sensor or ROI (sizes and offsets in multiples of
// 2), binning 1, Mono8/10/12/16 (packed formats too: images are unpacked) — the ADC depth
// follows the format; exposure 10 µs … 10 s; gain in dB (K × 10^(gain/20)); black level in DN;
// free run or software trigger (no hardware lines). Frame ids count from 1; device timestamps
// are the display's simulated clock plus the exposure; frame seeds are the frame ids, so a run
// is reproducible.
//
// The display must outlive the camera. One thread per camera (as every Camera).

#include <memory>

#include "camera_drivers/camera.h"
#include "mocks/mock_display.h"
#include "mocks/synthetic_optics.h"

namespace celestim {

class MockCamera final : public Camera {
 public:
  MockCamera(const MockDisplay& display, const SyntheticOpticsOptions& optics);

  CameraInfo info() const override;
  AppliedCameraSettings Configure(const CameraSettings& settings) override;
  AppliedCameraSettings applied() const override { return applied_; }
  std::vector<CameraFeature> Features() const override;
  void Start() override { streaming_ = true; }
  void Stop() override { streaming_ = false; }
  bool streaming() const override { return streaming_; }
  void SoftwareTrigger() override;
  Frame Grab(double timeout_s) override;
  StreamStatistics statistics() const override { return statistics_; }

  // The bench's pitch / yaw stage (geometric calibration turns the camera between views).
  void SetMount(const MountAttitude& mount) { optics_.SetMount(mount); }
  const SyntheticOptics& optics() const { return optics_; }
  // Mean photons per pixel of what the camera would see now (full sensor, no noise).
  cv::Mat ExpectedPhotons() const;

 private:
  EmvaSensorOptions SensorNow() const;

  const MockDisplay& display_;
  SyntheticOptics optics_;
  SensorFixedPatterns patterns_;
  AppliedCameraSettings applied_;
  double base_gain_dn_per_e_;
  bool streaming_ = false;
  bool triggered_ = false;
  std::uint64_t next_frame_id_ = 1;
  StreamStatistics statistics_;
};

}  // namespace celestim
