// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "calibration/patterns.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"

namespace celestim {
namespace {

cv::Ptr<cv::aruco::Dictionary> Dictionary() {
  return cv::aruco::getPredefinedDictionary(cv::aruco::DICT_5X5_250);
}

cv::Ptr<cv::aruco::CharucoBoard> Board(const CharucoPattern& p) {
  return cv::aruco::CharucoBoard::create(p.squares_x,
                                         p.squares_y,
                                         static_cast<float>(p.side_px),
                                         static_cast<float>(p.side_px * p.marker_fraction),
                                         Dictionary());
}

// 8-bit copy stretched between the 0.5th and 99.5th percentiles (detection wants contrast).
cv::Mat Stretch8(const cv::Mat& image) {
  cv::Mat f;
  image.convertTo(f, CV_32F);
  double lo = 0, hi = 0;
  cv::minMaxLoc(f, &lo, &hi);
  if (hi <= lo) hi = lo + 1;
  cv::Mat out;
  f.convertTo(out, CV_8U, 255.0 / (hi - lo), -lo * 255.0 / (hi - lo));
  return out;
}

}  // namespace

CharucoPattern CharucoPattern::ForScreen(cv::Size screen_size, int squares, double fill) {
  if (squares < 3 || squares > 40 || !(fill > 0 && fill <= 1)) {
    throw InputError("ChArUco board needs 3 … 40 squares and a fill in (0, 1]");
  }
  CharucoPattern p;
  p.screen_size = screen_size;
  const int shorter = std::min(screen_size.width, screen_size.height);
  p.side_px = static_cast<int>(std::floor(shorter * fill / squares));
  if (p.side_px < 8) throw InputError("screen too small for a ChArUco board");
  p.squares_x = std::min(40, static_cast<int>(screen_size.width * fill / p.side_px));
  p.squares_y = std::min(40, static_cast<int>(screen_size.height * fill / p.side_px));
  p.origin = {(screen_size.width - p.squares_x * p.side_px) / 2,
              (screen_size.height - p.squares_y * p.side_px) / 2};
  return p;
}

cv::Mat CharucoPattern::Draw() const {
  cv::Mat board;
  Board(*this)->draw(cv::Size(squares_x * side_px, squares_y * side_px), board, 0, 1);
  cv::Mat screen(screen_size, CV_8UC1, cv::Scalar(255));
  board.copyTo(screen(cv::Rect(origin, board.size())));
  return screen;
}

cv::Point2d CharucoPattern::CornerOnScreen(int id) const {
  const int col = id % (squares_x - 1), row = id / (squares_x - 1);
  return {origin.x + (col + 1.0) * side_px, origin.y + (row + 1.0) * side_px};
}

CharucoDetection DetectCharuco(const cv::Mat& image, const CharucoPattern& pattern) {
  CharucoDetection detection;
  const cv::Mat gray = Stretch8(image);
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  cv::aruco::detectMarkers(gray, Dictionary(), marker_corners, marker_ids);
  if (marker_ids.size() < 2) return detection;
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(
      marker_corners, marker_ids, gray, Board(pattern), corners, ids);
  if (ids.size() < 4) return detection;
  // Refine again on the full-depth image with a tight criterion: interpolateCornersCharuco
  // stops at 0.01 px on the 8-bit copy.
  cv::Mat f;
  image.convertTo(f, CV_32F);
  // Half window: well inside the gap between the corner and the markers of its squares
  // ((1 − marker_fraction) / 2 of a square), which would otherwise bias the corner.
  const double marker_side_px = cv::norm(marker_corners[0][0] - marker_corners[0][1]);
  const double square_px = marker_side_px / pattern.marker_fraction;
  const double gap_px = 0.5 * (1 - pattern.marker_fraction) * square_px;
  const int window = std::clamp(static_cast<int>(0.7 * gap_px), 2, 10);
  cv::cornerSubPix(f,
                   corners,
                   cv::Size(window, window),
                   cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  for (std::size_t i = 0; i < ids.size(); ++i) {
    detection.ids.push_back(ids[i]);
    // OpenCV puts pixel centres at integers; ours are at +0.5.
    detection.camera_px.emplace_back(corners[i].x + 0.5, corners[i].y + 0.5);
  }
  return detection;
}

void PhaseShiftOptions::Check() const {
  if (steps < 3 || steps > 64) throw InputError("phase shift steps must be 3 … 64");
  if (!(fine_period_px >= 4)) throw InputError("phase shift fine period must be ≥ 4 px");
  if (!(period_ratio > 1 && period_ratio <= 32)) {
    throw InputError("phase shift period ratio must be in (1, 32]");
  }
  if (!(prior_period_ratio >= 1 && prior_period_ratio <= 32)) {
    throw InputError("phase shift prior period ratio must be in [1, 32]");
  }
  if (!(min_modulation_fraction >= 0 && min_modulation_fraction < 1)) {
    throw InputError("phase shift min_modulation_fraction must be in [0, 1)");
  }
}

double PhaseShiftOffset(double extent_px) { return 0.05 * extent_px; }

std::vector<double> PhaseShiftPeriods(double extent_px,
                                      const PhaseShiftOptions& options,
                                      bool with_prior) {
  options.Check();
  if (with_prior)
    return {options.fine_period_px * options.prior_period_ratio, options.fine_period_px};
  const double coarse = 1.1 * extent_px;
  const int steps = std::max(
      1,
      static_cast<int>(std::ceil(
          std::log(coarse / options.fine_period_px) / std::log(options.period_ratio) - 1e-9)));
  const double ratio = std::pow(coarse / options.fine_period_px, 1.0 / steps);
  std::vector<double> periods{coarse};
  for (int i = 1; i <= steps; ++i) periods.push_back(coarse / std::pow(ratio, i));
  periods.back() = options.fine_period_px;
  return periods;
}

cv::Mat PhaseShiftFrame(cv::Size screen_size, Axis axis, double period_px, int step, int steps) {
  const double extent = axis == Axis::kX ? screen_size.width : screen_size.height;
  const double offset = PhaseShiftOffset(extent);
  const double shift = 2 * std::numbers::pi * step / steps;
  constexpr double kContrast = 0.9;
  const int n = axis == Axis::kX ? screen_size.width : screen_size.height;
  std::vector<std::uint16_t> profile(n);
  for (int i = 0; i < n; ++i) {
    const double theta = 2 * std::numbers::pi * (i + 0.5 + offset) / period_px - shift;
    const double level = 0.5 + 0.5 * kContrast * std::cos(theta);
    profile[i] = static_cast<std::uint16_t>(std::lround(level * 65535));
  }
  cv::Mat frame(screen_size, CV_16UC1);
  for (int r = 0; r < screen_size.height; ++r) {
    auto* row = frame.ptr<std::uint16_t>(r);
    for (int c = 0; c < screen_size.width; ++c) row[c] = profile[axis == Axis::kX ? c : r];
  }
  return frame;
}

cv::Mat DecodePhaseShift(const std::vector<std::vector<cv::Mat>>& frames,
                         double extent_px,
                         const PhaseShiftOptions& options,
                         const cv::Mat& prior) {
  const bool with_prior = !prior.empty();
  const std::vector<double> periods = PhaseShiftPeriods(extent_px, options, with_prior);
  if (frames.size() != periods.size()) {
    throw InputError("phase shift decoding needs " + std::to_string(periods.size()) +
                     " periods of frames, got " + std::to_string(frames.size()));
  }
  const int n = options.steps;
  const cv::Size size = frames[0][0].size();
  std::vector<double> cosines(n), sines(n);
  for (int k = 0; k < n; ++k) {
    cosines[k] = std::cos(2 * std::numbers::pi * k / n);
    sines[k] = std::sin(2 * std::numbers::pi * k / n);
  }
  // Phase and modulation per period.
  std::vector<cv::Mat> phase(periods.size()), modulation(periods.size());
  for (std::size_t p = 0; p < periods.size(); ++p) {
    if (static_cast<int>(frames[p].size()) != n) {
      throw InputError("phase shift decoding needs " + std::to_string(n) + " frames per period");
    }
    cv::Mat c = cv::Mat::zeros(size, CV_64FC1), s = cv::Mat::zeros(size, CV_64FC1);
    for (int k = 0; k < n; ++k) {
      cv::Mat f;
      frames[p][k].convertTo(f, CV_64F);
      cv::scaleAdd(f, cosines[k], c, c);
      cv::scaleAdd(f, sines[k], s, s);
    }
    cv::phase(c, s, phase[p]);  // atan2(s, c) in [0, 2π)
    cv::magnitude(c, s, modulation[p]);
  }
  // Threshold on the fine modulation relative to a high percentile (robust to hot pixels).
  cv::Mat fine_mod;
  modulation.back().convertTo(fine_mod, CV_32F);
  std::vector<float> values(fine_mod.begin<float>(), fine_mod.end<float>());
  const std::size_t k99 = values.size() * 99 / 100;
  std::nth_element(values.begin(), values.begin() + k99, values.end());
  const double threshold = options.min_modulation_fraction * values[k99];

  const double offset = PhaseShiftOffset(extent_px);
  cv::Mat coordinate(size, CV_32FC1);
  const double two_pi = 2 * std::numbers::pi;
  for (int r = 0; r < size.height; ++r) {
    float* out = coordinate.ptr<float>(r);
    for (int c = 0; c < size.width; ++c) {
      if (fine_mod.at<float>(r, c) < threshold) {
        out[c] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      // Coarsest: s + offset = P θ / 2π directly, or the prior's coordinate.
      double shifted = with_prior ? prior.at<float>(r, c) + offset
                                  : periods[0] * phase[0].at<double>(r, c) / two_pi;
      if (!std::isfinite(shifted)) {
        out[c] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      for (std::size_t p = with_prior ? 0 : 1; p < periods.size(); ++p) {
        const double fraction = phase[p].at<double>(r, c) / two_pi;
        const double order = std::round(shifted / periods[p] - fraction);
        shifted = periods[p] * (order + fraction);
      }
      out[c] = static_cast<float>(shifted - offset);
    }
  }
  return coordinate;
}

}  // namespace celestim
