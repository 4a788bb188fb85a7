// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A display that presents into memory: the screen of the bench as a radiance map that a
// synthetic camera (through a model of the collimator) can look at.
//
// Drive codes are exactly those the GLFW display shows (ComposeScreenCodes, display/
// presentation.h). Emission model per screen pixel, a "gain-offset-gamma" display:
//   L(code) = black + (peak − black) · (code / (2^bits − 1))^gamma      [cd/m², pixel mean]
// as a photometer measures it over many pixels. The light leaves through a centred square
// aperture covering `fill_factor` of the pixel (the rest is the black matrix), so the aperture
// itself has L / fill_factor and the gaps 0. Radiance = luminance / luminous efficacy of the
// screen's white spectrum.
//
// The radiance screen has `oversampling` samples per pixel along each axis, each the exact mean
// over its area (so the screen-door pattern is resolved when oversampling > 1 and only the
// average remains at 1). Screen coordinates are screen pixels with pixel centres at +0.5, as
// images (core/camera_model.h); the sample pitch is pixel_pitch_um / oversampling.
//
// Time is simulated: each Show() presents at the next vertical blank of a `refresh_hz` clock
// that starts at 0 s, and Hold() advances the clock.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "display/display.h"

namespace celestim {

struct MockDisplayOptions {
  // Defaults: the TinyV3RSE screen (1440² px, 44.1 µm), a typical LCD otherwise.
  int width_px = 1440;
  int height_px = 1440;
  int bit_depth = 8;
  double pixel_pitch_um = 44.1;
  double gamma = 2.2;
  double black_luminance_cd_m2 = 0.3;
  double peak_luminance_cd_m2 = 300.0;
  double fill_factor = 0.8;  // emitting fraction of the pixel area, (0, 1]
  // lm/W of the white spectrum: about 250–300 for white-LED backlit LCDs; 683 at 555 nm.
  double luminous_efficacy_lm_per_w = 250.0;
  int oversampling = 1;  // radiance samples per pixel along each axis, 1 … 16
  double refresh_hz = 60.0;
  PresentationOptions presentation;

  void Check() const;
};

class MockDisplay final : public Display {
 public:
  explicit MockDisplay(const MockDisplayOptions& options);

  int width_px() const override { return options_.width_px; }
  int height_px() const override { return options_.height_px; }
  int bit_depth() const override { return options_.bit_depth; }
  double refresh_hz() const override { return options_.refresh_hz; }
  std::string Describe() const override;
  void SetPresentation(const PresentationOptions& options) override;
  const PresentationOptions& presentation() const override { return options_.presentation; }
  PresentTiming Show(const cv::Mat& image, std::uint32_t frame_id) override;
  bool Hold(double seconds) override;
  cv::Mat LastFrame() const override { return codes_; }
  void Close() override {}

  const MockDisplayOptions& options() const { return options_; }
  // Mean luminance of a pixel driven with `code` (cd/m²), and its radiance (W m⁻² sr⁻¹).
  double PixelLuminance(std::uint32_t code) const;
  double PixelRadiance(std::uint32_t code) const;
  // Drive codes of the current frame (CV_16UC1, screen size).
  const cv::Mat& codes() const { return codes_; }
  // Radiance screen (CV_32FC1, W m⁻² sr⁻¹), oversampling × the screen size.
  const cv::Mat& radiance() const { return radiance_; }
  double sample_pitch_um() const { return options_.pixel_pitch_um / options_.oversampling; }
  // Radiance at a screen point (screen pixels): the aperture radiance inside the emitting square
  // of a pixel, 0 in the gaps and off the screen. For cameras that trace rays to the screen.
  double RadianceAt(double x_px, double y_px) const;
  double now_s() const { return clock_s_; }

 private:
  void Render();

  MockDisplayOptions options_;
  cv::Mat codes_;
  cv::Mat radiance_;
  cv::Mat coverage_;  // oversampling², fraction of each sample inside the aperture
  std::vector<float> aperture_radiance_;  // per drive code: pixel radiance / fill factor
  double clock_s_ = 0;
  double last_presented_s_;
};

}  // namespace celestim
