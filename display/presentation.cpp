// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "display/presentation.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.h"
#include "display/frame_marker.h"

namespace celestim {
namespace {

std::string SizeText(const cv::Size& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

// floor(x + 1/2) clamped to [0, max]: round half up, the rule the documented quantisation uses.
std::uint32_t RoundHalfUp(double x, std::uint32_t max) {
  const double r = std::floor(x + 0.5);
  if (!(r > 0)) return 0;
  if (r >= static_cast<double>(max)) return max;
  return static_cast<std::uint32_t>(r);
}

}  // namespace

void FrameMarkerOptions::Check() const {
  if (cell_px < 1 || cell_px > 256) {
    throw InputError("frame marker cell size must be 1 … 256 screen pixels, not " +
                     std::to_string(cell_px));
  }
  if (margin_px < 0) {
    throw InputError("frame marker margin must not be negative, not " + std::to_string(margin_px));
  }
}

double IntensityLut::Evaluate(double x) const {
  if (levels.empty()) return std::clamp(x, 0.0, 1.0);
  const double pos = std::clamp(x, 0.0, 1.0) * static_cast<double>(levels.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(pos), levels.size() - 2);
  const double t = pos - static_cast<double>(i);
  return t == 0 ? levels[i] : levels[i] + (levels[i + 1] - levels[i]) * t;
}

void IntensityLut::Check() const {
  if (levels.empty()) return;
  if (levels.size() < 2 || levels.size() > 65536) {
    throw InputError("intensity LUT must have 2 … 65536 entries, not " +
                     std::to_string(levels.size()));
  }
  for (std::size_t i = 0; i < levels.size(); ++i) {
    if (!std::isfinite(levels[i]) || levels[i] < 0 || levels[i] > 1) {
      throw InputError("intensity LUT entry " + std::to_string(i) + " is " +
                       std::to_string(levels[i]) + ", not a drive level in [0, 1]");
    }
  }
}

void PresentationOptions::Check() const {
  lut.Check();
  if (!std::isfinite(background_level) || background_level < 0 || background_level > 1) {
    throw InputError("background level must be in [0, 1], not " + std::to_string(background_level));
  }
  if (!centered && (offset_x_px < 0 || offset_y_px < 0)) {
    throw InputError("image offset must not be negative, not (" + std::to_string(offset_x_px) +
                     ", " + std::to_string(offset_y_px) + ")");
  }
  markers.Check();
}

cv::Point ImageOrigin(const cv::Size& image_size,
                      const cv::Size& screen_size,
                      const PresentationOptions& options) {
  const cv::Point origin = options.centered
                               ? cv::Point((screen_size.width - image_size.width) / 2,
                                           (screen_size.height - image_size.height) / 2)
                               : cv::Point(options.offset_x_px, options.offset_y_px);
  if (origin.x < 0 || origin.y < 0 || origin.x + image_size.width > screen_size.width ||
      origin.y + image_size.height > screen_size.height) {
    throw InputError("image " + SizeText(image_size) + " at (" + std::to_string(origin.x) + ", " +
                     std::to_string(origin.y) + ") does not fit on the " + SizeText(screen_size) +
                     " screen");
  }
  return origin;
}

void CheckDisplayImage(const cv::Mat& image, const std::string& what) {
  if (image.empty()) throw InputError(what + " is empty");
  if (image.type() != CV_8UC1 && image.type() != CV_16UC1) {
    throw InputError(what + " must be a single-channel 8- or 16-bit image, not " +
                     cv::typeToString(image.type()));
  }
}

std::uint32_t LevelToCode(double level, int screen_bits) {
  const std::uint32_t max = (1u << screen_bits) - 1u;
  return RoundHalfUp(level * max, max);
}

DriveCodeTable DriveCodeTable::Build(int input_bits,
                                     int screen_bits,
                                     const IntensityLut& lut,
                                     bool dither) {
  if (input_bits != 8 && input_bits != 16) {
    throw InputError("input bit depth must be 8 or 16, not " + std::to_string(input_bits));
  }
  if (screen_bits < 1 || screen_bits > 16) {
    throw InputError("screen bit depth must be 1 … 16, not " + std::to_string(screen_bits));
  }
  lut.Check();
  DriveCodeTable table;
  table.input_bits = input_bits;
  table.screen_bits = screen_bits;
  table.dither = dither;
  const std::uint64_t in_max = (1u << input_bits) - 1u;
  const std::uint64_t out_max = (1u << screen_bits) - 1u;
  const std::uint64_t scale = dither ? (1u << kDitherFractionBits) : 1u;
  const std::uint32_t entry_max = static_cast<std::uint32_t>(out_max * scale);
  table.entries.resize(in_max + 1);
  for (std::uint64_t v = 0; v <= in_max; ++v) {
    if (lut.empty()) {
      // Exact integer round half up of v · out_max · scale / in_max.
      table.entries[v] =
          static_cast<std::uint32_t>((2 * v * out_max * scale + in_max) / (2 * in_max));
      continue;
    }
    // Position v · (N − 1) / in_max split exactly into entry and remainder, so that inputs that
    // fall on an entry take its value with no rounding of the position.
    const std::uint64_t n1 = lut.levels.size() - 1;
    const std::uint64_t i = v * n1 / in_max, rem = v * n1 % in_max;
    double level = lut.levels[i];
    if (rem != 0) {
      level += (lut.levels[i + 1] - lut.levels[i]) * static_cast<double>(rem) /
               static_cast<double>(in_max);
    }
    table.entries[v] = RoundHalfUp(level * static_cast<double>(out_max * scale), entry_max);
  }
  return table;
}

cv::Mat ComposeScreenCodes(const cv::Mat& image,
                           std::uint32_t frame_id,
                           const cv::Size& screen_size,
                           int screen_bits,
                           const PresentationOptions& options) {
  options.Check();
  cv::Mat screen(
      screen_size, CV_16UC1, cv::Scalar(LevelToCode(options.background_level, screen_bits)));
  if (!image.empty()) {
    CheckDisplayImage(image);
    const cv::Point origin = ImageOrigin(image.size(), screen_size, options);
    const int input_bits = image.depth() == CV_8U ? 8 : 16;
    const DriveCodeTable table =
        DriveCodeTable::Build(input_bits, screen_bits, options.lut, options.dither);
    for (int row = 0; row < image.rows; ++row) {
      std::uint16_t* out = screen.ptr<std::uint16_t>(origin.y + row) + origin.x;
      const int y = origin.y + row;
      for (int col = 0; col < image.cols; ++col) {
        const std::uint32_t v =
            input_bits == 8 ? image.at<std::uint8_t>(row, col) : image.at<std::uint16_t>(row, col);
        out[col] = static_cast<std::uint16_t>(table.Code(v, origin.x + col, y));
      }
    }
  }
  if (options.markers.enabled) {
    DrawFrameMarker(screen,
                    MarkerRect(screen_size, options.markers),
                    frame_id,
                    static_cast<double>((1u << screen_bits) - 1u));
  }
  return screen;
}

}  // namespace celestim
