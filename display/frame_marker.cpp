// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "display/frame_marker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/errors.h"

namespace celestim {
namespace {

constexpr int kDataCols = kMarkerCols - 2;
constexpr int kDataRows = kMarkerRows - 2;
constexpr int kBits = kDataCols * kDataRows / 2;
static_assert(kBits == 48, "32 id bits + 16 CRC bits");

// A bit pair closer than this fraction of white − black is not read: it is no longer a clear
// black/white pair, and guessing would turn blur or a straddled exposure into a wrong id.
constexpr double kMinBitContrast = 0.25;
// A ring cell on the wrong side of mid-grey by less than this margin means no marker.
constexpr double kRingMargin = 0.25;

std::uint16_t Crc16CcittFalse(std::uint32_t value) {
  std::uint16_t crc = 0xFFFF;
  for (int byte = 3; byte >= 0; --byte) {
    crc ^= static_cast<std::uint16_t>(((value >> (8 * byte)) & 0xFFu) << 8);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000u) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021u)
                            : static_cast<std::uint16_t>(crc << 1);
    }
  }
  return crc;
}

bool RingWhite(int col, int row) { return (col + row) % 2 == 0; }

bool IsRing(int col, int row) {
  return row == 0 || row == kMarkerRows - 1 || col == 0 || col == kMarkerCols - 1;
}

// Bit k lives in the pair of inner cells (2·(k mod 6), k div 6) and its right neighbour.
void BitCells(int bit, int* col, int* row) {
  *row = 1 + bit / (kDataCols / 2);
  *col = 1 + 2 * (bit % (kDataCols / 2));
}

double Bilinear(const cv::Mat& image, double x, double y) {
  // Pixel centres at +0.5; clamped at the borders.
  const double fx = std::clamp(x - 0.5, 0.0, image.cols - 1.0);
  const double fy = std::clamp(y - 0.5, 0.0, image.rows - 1.0);
  const int x0 = std::min(static_cast<int>(fx), image.cols - 1);
  const int y0 = std::min(static_cast<int>(fy), image.rows - 1);
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const double tx = fx - x0, ty = fy - y0;
  auto at = [&](int c, int r) { return static_cast<double>(image.at<float>(r, c)); };
  return (1 - ty) * ((1 - tx) * at(x0, y0) + tx * at(x1, y0)) +
         ty * ((1 - tx) * at(x0, y1) + tx * at(x1, y1));
}

}  // namespace

std::array<bool, kMarkerCells> MarkerCells(std::uint32_t frame_id) {
  std::array<bool, kMarkerCells> cells{};
  for (int row = 0; row < kMarkerRows; ++row) {
    for (int col = 0; col < kMarkerCols; ++col) {
      if (IsRing(col, row)) cells[row * kMarkerCols + col] = RingWhite(col, row);
    }
  }
  const std::uint64_t word =
      (static_cast<std::uint64_t>(frame_id) << 16) | Crc16CcittFalse(frame_id);
  for (int bit = 0; bit < kBits; ++bit) {
    const bool one = (word >> (kBits - 1 - bit)) & 1u;
    int col = 0, row = 0;
    BitCells(bit, &col, &row);
    cells[row * kMarkerCols + col] = one;
    cells[row * kMarkerCols + col + 1] = !one;
  }
  return cells;
}

cv::Rect MarkerRect(const cv::Size& screen_size, const FrameMarkerOptions& options) {
  options.Check();
  const int w = kMarkerCols * options.cell_px, h = kMarkerRows * options.cell_px;
  if (w + options.margin_px > screen_size.width || h + options.margin_px > screen_size.height) {
    throw InputError("frame marker (" + std::to_string(w) + "x" + std::to_string(h) +
                     " px plus a margin of " + std::to_string(options.margin_px) +
                     ") does not fit on the " + std::to_string(screen_size.width) + "x" +
                     std::to_string(screen_size.height) + " screen");
  }
  const bool right = options.corner == Corner::kTopRight || options.corner == Corner::kBottomRight;
  const bool bottom =
      options.corner == Corner::kBottomLeft || options.corner == Corner::kBottomRight;
  const int x = right ? screen_size.width - options.margin_px - w : options.margin_px;
  const int y = bottom ? screen_size.height - options.margin_px - h : options.margin_px;
  return cv::Rect(x, y, w, h);
}

void DrawFrameMarker(
    cv::Mat& screen, const cv::Rect& patch, std::uint32_t frame_id, double white, double black) {
  CV_Assert(screen.channels() == 1 && patch.width % kMarkerCols == 0 &&
            patch.height % kMarkerRows == 0 &&
            patch.width / kMarkerCols == patch.height / kMarkerRows);
  const int cell = patch.width / kMarkerCols;
  const std::array<bool, kMarkerCells> cells = MarkerCells(frame_id);
  for (int row = 0; row < kMarkerRows; ++row) {
    for (int col = 0; col < kMarkerCols; ++col) {
      const cv::Rect r(patch.x + col * cell, patch.y + row * cell, cell, cell);
      screen(r).setTo(cv::Scalar(cells[row * kMarkerCols + col] ? white : black));
    }
  }
}

std::string MarkerDecodeResult::Describe() const {
  switch (status) {
    case MarkerStatus::kOk:
      return "frame " + std::to_string(frame_id);
    case MarkerStatus::kNoMarker:
      return "no frame marker";
    case MarkerStatus::kAmbiguousBit:
      return "frame marker with an unreadable bit (contrast " + std::to_string(min_bit_contrast) +
             ")";
    case MarkerStatus::kChecksumMismatch:
      return "frame marker with a checksum mismatch";
  }
  return "?";
}

MarkerDecodeResult DecodeFrameMarker(const cv::Mat& image,
                                     const std::function<cv::Point2d(cv::Point2d)>& marker_to_image,
                                     double sample_spread) {
  if (image.empty() || image.channels() != 1 ||
      (image.depth() != CV_8U && image.depth() != CV_16U && image.depth() != CV_32F)) {
    throw InputError("frame marker decoding needs a single-channel 8-bit, 16-bit or float image");
  }
  // Convert only the part of the image under the patch (plus a border for the bilinear taps).
  double min_x = std::numeric_limits<double>::max(), min_y = min_x;
  double max_x = std::numeric_limits<double>::lowest(), max_y = max_x;
  for (const cv::Point2d corner : {cv::Point2d(0, 0),
                                   cv::Point2d(kMarkerCols, 0),
                                   cv::Point2d(0, kMarkerRows),
                                   cv::Point2d(kMarkerCols, kMarkerRows)}) {
    const cv::Point2d p = marker_to_image(corner);
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  }
  MarkerDecodeResult result;
  const cv::Rect bounds = cv::Rect(cv::Point(static_cast<int>(std::floor(min_x)) - 2,
                                             static_cast<int>(std::floor(min_y)) - 2),
                                   cv::Point(static_cast<int>(std::ceil(max_x)) + 2,
                                             static_cast<int>(std::ceil(max_y)) + 2)) &
                          cv::Rect(0, 0, image.cols, image.rows);
  if (bounds.empty()) return result;
  cv::Mat roi;
  image(bounds).convertTo(roi, CV_32F);

  std::array<double, kMarkerCells> value{};
  for (int row = 0; row < kMarkerRows; ++row) {
    for (int col = 0; col < kMarkerCols; ++col) {
      double sum = 0;
      for (int j = -1; j <= 1; ++j) {
        for (int i = -1; i <= 1; ++i) {
          const cv::Point2d p =
              marker_to_image({col + 0.5 + i * sample_spread, row + 0.5 + j * sample_spread});
          sum += Bilinear(roi, p.x - bounds.x, p.y - bounds.y);
        }
      }
      value[row * kMarkerCols + col] = sum / 9.0;
    }
  }

  double white = 0, black = 0;
  int n_white = 0, n_black = 0;
  for (int row = 0; row < kMarkerRows; ++row) {
    for (int col = 0; col < kMarkerCols; ++col) {
      if (!IsRing(col, row)) continue;
      (RingWhite(col, row) ? white : black) += value[row * kMarkerCols + col];
      ++(RingWhite(col, row) ? n_white : n_black);
    }
  }
  result.white_level = white / n_white;
  result.black_level = black / n_black;
  const double contrast = result.white_level - result.black_level;
  if (!(contrast > 0)) return result;
  const double mid = 0.5 * (result.white_level + result.black_level);
  for (int row = 0; row < kMarkerRows; ++row) {
    for (int col = 0; col < kMarkerCols; ++col) {
      if (!IsRing(col, row)) continue;
      const double side = (value[row * kMarkerCols + col] - mid) / contrast;
      if ((RingWhite(col, row) ? side : -side) < kRingMargin) return result;
    }
  }

  std::uint64_t word = 0;
  result.min_bit_contrast = std::numeric_limits<double>::max();
  for (int bit = 0; bit < kBits; ++bit) {
    int col = 0, row = 0;
    BitCells(bit, &col, &row);
    const double d =
        (value[row * kMarkerCols + col] - value[row * kMarkerCols + col + 1]) / contrast;
    result.min_bit_contrast = std::min(result.min_bit_contrast, std::abs(d));
    word = (word << 1) | (d > 0 ? 1u : 0u);
  }
  if (result.min_bit_contrast < kMinBitContrast) {
    result.status = MarkerStatus::kAmbiguousBit;
    return result;
  }
  const auto id = static_cast<std::uint32_t>(word >> 16);
  if (Crc16CcittFalse(id) != static_cast<std::uint16_t>(word & 0xFFFFu)) {
    result.status = MarkerStatus::kChecksumMismatch;
    return result;
  }
  result.status = MarkerStatus::kOk;
  result.frame_id = id;
  return result;
}

MarkerDecodeResult DecodeFrameMarker(const cv::Mat& image,
                                     const cv::Rect2d& patch,
                                     double sample_spread) {
  const double sx = patch.width / kMarkerCols, sy = patch.height / kMarkerRows;
  return DecodeFrameMarker(
      image,
      [&](cv::Point2d m) { return cv::Point2d(patch.x + m.x * sx, patch.y + m.y * sy); },
      sample_spread);
}

}  // namespace celestim
