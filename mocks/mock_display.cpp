// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mocks/mock_display.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/errors.h"
#include "display/frame_marker.h"

namespace celestim {
namespace {

bool Positive(double v) { return std::isfinite(v) && v > 0; }

// Length of [a0, a1] ∩ [b0, b1].
double Overlap(double a0, double a1, double b0, double b1) {
  return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
}

}  // namespace

void MockDisplayOptions::Check() const {
  if (width_px < 1 || height_px < 1 || width_px > 16384 || height_px > 16384) {
    throw InputError("mock display size " + std::to_string(width_px) + "x" +
                     std::to_string(height_px) + " is not 1 … 16384 pixels a side");
  }
  if (bit_depth < 1 || bit_depth > 16) {
    throw InputError("mock display bit depth must be 1 … 16, not " + std::to_string(bit_depth));
  }
  if (!Positive(pixel_pitch_um)) throw InputError("mock display pixel pitch must be > 0 µm");
  if (!Positive(gamma)) throw InputError("mock display gamma must be > 0");
  if (!std::isfinite(black_luminance_cd_m2) || black_luminance_cd_m2 < 0 ||
      !Positive(peak_luminance_cd_m2) || black_luminance_cd_m2 >= peak_luminance_cd_m2) {
    throw InputError("mock display luminances must satisfy 0 ≤ black < peak, not black " +
                     std::to_string(black_luminance_cd_m2) + ", peak " +
                     std::to_string(peak_luminance_cd_m2) + " cd/m²");
  }
  if (!Positive(fill_factor) || fill_factor > 1) {
    throw InputError("mock display fill factor must be in (0, 1], not " +
                     std::to_string(fill_factor));
  }
  if (!Positive(luminous_efficacy_lm_per_w) || luminous_efficacy_lm_per_w > 683.002) {
    throw InputError("mock display luminous efficacy must be in (0, 683] lm/W, not " +
                     std::to_string(luminous_efficacy_lm_per_w));
  }
  if (oversampling < 1 || oversampling > 16) {
    throw InputError("mock display oversampling must be 1 … 16, not " +
                     std::to_string(oversampling));
  }
  if (static_cast<double>(width_px) * height_px * oversampling * oversampling > 4e8) {
    throw InputError("mock display radiance screen would exceed 4·10⁸ samples");
  }
  if (!Positive(refresh_hz)) throw InputError("mock display refresh rate must be > 0 Hz");
  presentation.Check();
}

MockDisplay::MockDisplay(const MockDisplayOptions& options)
    : options_(options), last_presented_s_(std::numeric_limits<double>::quiet_NaN()) {
  options_.Check();
  if (options_.presentation.markers.enabled) MarkerRect(size(), options_.presentation.markers);
  const int k = options_.oversampling;
  // Aperture: a centred square of side √fill_factor (pixel units); each sample's coverage is its
  // exact overlap with it, so the mean over a pixel is exactly fill_factor.
  const double side = std::sqrt(options_.fill_factor);
  const double a0 = 0.5 - 0.5 * side, a1 = 0.5 + 0.5 * side;
  coverage_.create(k, k, CV_64FC1);
  for (int i = 0; i < k; ++i) {
    const double oy = Overlap(static_cast<double>(i) / k, static_cast<double>(i + 1) / k, a0, a1);
    for (int j = 0; j < k; ++j) {
      const double ox = Overlap(static_cast<double>(j) / k, static_cast<double>(j + 1) / k, a0, a1);
      coverage_.at<double>(i, j) = ox * oy * k * k;
    }
  }
  const std::uint32_t max = (1u << options_.bit_depth) - 1u;
  aperture_radiance_.resize(max + 1);
  for (std::uint32_t c = 0; c <= max; ++c) {
    aperture_radiance_[c] = static_cast<float>(PixelRadiance(c) / options_.fill_factor);
  }
  codes_ = ComposeScreenCodes(cv::Mat(), 0, size(), options_.bit_depth, options_.presentation);
  Render();
}

std::string MockDisplay::Describe() const {
  std::ostringstream s;
  s << "mock display " << options_.width_px << "x" << options_.height_px << ", "
    << options_.bit_depth << " bits, " << options_.pixel_pitch_um << " um pitch, gamma "
    << options_.gamma << ", " << options_.black_luminance_cd_m2 << " to "
    << options_.peak_luminance_cd_m2 << " cd/m2, fill factor " << options_.fill_factor << ", "
    << options_.refresh_hz << " Hz";
  return s.str();
}

void MockDisplay::SetPresentation(const PresentationOptions& options) {
  options.Check();
  if (options.markers.enabled) MarkerRect(size(), options.markers);
  options_.presentation = options;
}

double MockDisplay::PixelLuminance(std::uint32_t code) const {
  const double max = static_cast<double>((1u << options_.bit_depth) - 1u);
  const double x = std::min(static_cast<double>(code), max) / max;
  return options_.black_luminance_cd_m2 +
         (options_.peak_luminance_cd_m2 - options_.black_luminance_cd_m2) *
             std::pow(x, options_.gamma);
}

double MockDisplay::PixelRadiance(std::uint32_t code) const {
  return PixelLuminance(code) / options_.luminous_efficacy_lm_per_w;
}

void MockDisplay::Render() {
  const int k = options_.oversampling;
  radiance_.create(options_.height_px * k, options_.width_px * k, CV_32FC1);
  std::vector<float> coverage(static_cast<std::size_t>(k) * k);
  for (int i = 0; i < k * k; ++i)
    coverage[i] = static_cast<float>(coverage_.at<double>(i / k, i % k));
  for (int y = 0; y < options_.height_px; ++y) {
    const auto* code = codes_.ptr<std::uint16_t>(y);
    for (int i = 0; i < k; ++i) {
      float* out = radiance_.ptr<float>(y * k + i);
      for (int x = 0; x < options_.width_px; ++x) {
        const float l = aperture_radiance_[code[x]];
        for (int j = 0; j < k; ++j) out[x * k + j] = l * coverage[i * k + j];
      }
    }
  }
}

double MockDisplay::RadianceAt(double x_px, double y_px) const {
  if (!(x_px >= 0 && y_px >= 0 && x_px < options_.width_px && y_px < options_.height_px)) return 0;
  const int x = static_cast<int>(x_px), y = static_cast<int>(y_px);
  const double half = 0.5 * std::sqrt(options_.fill_factor);
  if (std::abs(x_px - x - 0.5) > half || std::abs(y_px - y - 0.5) > half) return 0;
  return aperture_radiance_[codes_.at<std::uint16_t>(y, x)];
}

PresentTiming MockDisplay::Show(const cv::Mat& image, std::uint32_t frame_id) {
  PresentTiming timing;
  timing.frame_id = frame_id;
  timing.clock = PresentClock::kSimulated;
  timing.show_s = clock_s_;
  codes_ = ComposeScreenCodes(image, frame_id, size(), options_.bit_depth, options_.presentation);
  Render();
  // The next vertical blank strictly after now: a frame is never shown at the blank at which
  // it is submitted, as with a real swap.
  const double period = 1.0 / options_.refresh_hz;
  const double vblank = std::floor(clock_s_ / period + 1e-9) + 1;
  timing.swap_s = clock_s_;
  timing.presented_s = vblank * period;
  timing.vblank_count = static_cast<std::int64_t>(vblank);
  timing.interval_s = timing.presented_s - last_presented_s_;
  last_presented_s_ = timing.presented_s;
  clock_s_ = timing.presented_s;
  return timing;
}

bool MockDisplay::Hold(double seconds) {
  clock_s_ += std::max(0.0, seconds);
  return true;
}

}  // namespace celestim
