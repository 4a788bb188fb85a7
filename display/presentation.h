// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// What a display puts on its screen for an image: placement, intensity LUT, quantisation to the
// screen's bit depth, optional dithering and the frame marker, as drive codes (the integers the
// monitor receives, 0 … 2^bits − 1 per channel, the same on R, G and B).
//
// This is the reference both implementations follow: the GLFW display computes the same codes
// on the GPU (display/glfw_display.cpp) and the mock display computes them with
// ComposeScreenCodes() before applying its emission model (mocks/mock_display.h). Every step is
// integer arithmetic on tables built here in double precision, so the GPU result is bit-exact
// with this code on any OpenGL 3.3 implementation.
//
// Quantisation (documented behaviour, asserted by the tests). For an input code v of an n-bit
// image (n = 8 or 16, full scale V = 2^n − 1) on a D-bit screen (full scale M = 2^D − 1):
//   level(v) = v / V without a LUT, or the LUT interpolated at v / V (IntensityLut);
//   no dithering:   code = floor(level · M + 1/2)                  (round half up);
//   dithering:      e = floor(level · M · 64 + 1/2), code = floor((e + b(x, y)) / 64), where
//                   b ∈ {0 … 63} is the 8×8 Bayer threshold of screen pixel (x, y); over any
//                   aligned 8×8 block the mean code is exactly e / 64.
// So a 16-bit image on a 10-bit screen shows floor(v · 1023 / 65535 + 1/2) without dithering;
// on an 8-bit screen floor(v / 257 + 1/2).

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace celestim {

enum class Corner { kTopLeft, kTopRight, kBottomLeft, kBottomRight };

// A coded patch of kMarkerCols × kMarkerRows cells drawn over the screen in one corner, encoding
// the frame id (display/frame_marker.h). Cells are 0 or full scale, not passed through the LUT,
// so that a camera sees the largest contrast the screen has.
struct FrameMarkerOptions {
  bool enabled = false;
  Corner corner = Corner::kTopLeft;
  // Side of one cell in screen pixels. A camera needs about three of its pixels per cell to read
  // the marker; at TinyV3RSE's 1.45 screen pixels per camera pixel that is 4–5 screen pixels.
  int cell_px = 6;
  int margin_px = 0;  // gap between the patch and the screen corner

  void Check() const;
};

// Photometric calibration: the drive level (fraction of the screen's full scale, 0 … 1) to send
// for each input level. Entry k is the drive level for input k / (N − 1) of full scale; between
// entries the level is interpolated linearly. With N = 256 an 8-bit image is looked up without
// interpolation, and N = 65536 serves 8- and 16-bit images without interpolation
// (65535 = 255 · 257).
struct IntensityLut {
  std::vector<double> levels;  // empty: identity

  bool empty() const { return levels.empty(); }
  // Drive level for input level x ∈ [0, 1].
  double Evaluate(double x) const;
  // Throws InputError unless there are ≥ 2 entries, each finite and in [0, 1].
  void Check() const;
};

struct PresentationOptions {
  // Placement of the image's top-left pixel: centred (rounded down to whole pixels) or at
  // (offset_x_px, offset_y_px) from the screen's top-left corner. Always whole pixels, so image
  // pixel (col, row) is screen pixel (x0 + col, y0 + row): no resampling.
  bool centered = true;
  int offset_x_px = 0;
  int offset_y_px = 0;
  IntensityLut lut;
  bool dither = false;
  double background_level = 0.0;  // drive level of screen pixels outside the image, 0 … 1
  FrameMarkerOptions markers;

  void Check() const;
};

// Screen pixel of the image's top-left pixel. Throws InputError when the image does not fit on
// the screen entirely (a cropped image would lose pixels silently).
cv::Point ImageOrigin(const cv::Size& image_size,
                      const cv::Size& screen_size,
                      const PresentationOptions& options);

// Throws InputError unless `image` is a non-empty CV_8UC1 or CV_16UC1 image.
void CheckDisplayImage(const cv::Mat& image, const std::string& what = "image");

// 8×8 ordered-dither (Bayer) threshold of screen pixel (x, y): 0 … 63.
inline std::uint32_t BayerThreshold(int x, int y) {
  const std::uint32_t ux = static_cast<std::uint32_t>(x), uy = static_cast<std::uint32_t>(y);
  std::uint32_t v = 0;
  for (int bit = 0; bit < 3; ++bit) {
    v = (v << 1) | (((ux ^ uy) >> bit) & 1u);
    v = (v << 1) | ((uy >> bit) & 1u);
  }
  return v;
}

constexpr int kDitherFractionBits = 6;  // 64 levels between codes: the 8×8 Bayer matrix

// Per-input-code table: entry[v] is the drive code (no dithering) or the drive level in 1/64
// codes (dithering) for input code v. The GPU looks entries up in a texture of 256 columns.
struct DriveCodeTable {
  int input_bits = 8;
  int screen_bits = 8;
  bool dither = false;
  std::vector<std::uint32_t> entries;  // 2^input_bits entries

  static DriveCodeTable Build(int input_bits,
                              int screen_bits,
                              const IntensityLut& lut,
                              bool dither);
  std::uint32_t Code(std::uint32_t input, int x, int y) const {
    const std::uint32_t e = entries[input];
    return dither ? (e + BayerThreshold(x, y)) >> kDitherFractionBits : e;
  }
};

// Drive code of a drive level (background): floor(level · M + 1/2).
std::uint32_t LevelToCode(double level, int screen_bits);

// The screen as drive codes (CV_16UC1, screen_size) for `image` shown with `options` on a
// `screen_bits`-deep screen, with the frame marker of `frame_id` when enabled. Throws
// InputError for an unsupported image or one that does not fit.
cv::Mat ComposeScreenCodes(const cv::Mat& image,
                           std::uint32_t frame_id,
                           const cv::Size& screen_size,
                           int screen_bits,
                           const PresentationOptions& options);

}  // namespace celestim
