// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Calibration patterns shown on the bench screen and their decoding in camera images.
//
// ChArUco board (OpenCV aruco, DICT_5X5_250): squares of whole screen pixels, black top-left,
// so chessboard corner k lies exactly on a pixel boundary: screen coordinates
// (x0 + (k % (nx − 1) + 1) · side, y0 + (k / (nx − 1) + 1) · side) with pixel centres at +0.5.
//
// Phase shifting: for a screen axis and a period P (screen pixels), N frames
//   level_k(s) = 0.5 + 0.45 · cos(2π (s + offset) / P − 2π k / N),  k = 0 … N − 1
// evaluated at each screen pixel centre s. Decoding a camera pixel's N values I_k gives
// φ = atan2(Σ I_k sin(2πk/N), Σ I_k cos(2πk/N)) — insensitive to the pixel's gain and offset
// and to harmonics of order < N − 1 (the display's gamma) — and the screen coordinate
// s = P φ / 2π − offset, unwrapped from the coarsest period (longer than the screen, so
// unambiguous) to the finest, each giving the fringe order of the next.

#include <opencv2/core.hpp>
#include <vector>

namespace celestim {

struct CharucoPattern {
  cv::Size screen_size;
  int squares_x = 12;
  int squares_y = 12;
  int side_px = 0;   // square side, screen pixels
  cv::Point origin;  // top-left corner of the board on the screen
  double marker_fraction = 0.6;

  // A board of `squares` squares along the screen's shorter side, filling `fill` of it.
  static CharucoPattern ForScreen(cv::Size screen_size, int squares = 12, double fill = 0.96);
  // The screen image (CV_8UC1, screen size; white around the board).
  cv::Mat Draw() const;
  int CornerCount() const { return (squares_x - 1) * (squares_y - 1); }
  // Screen coordinates of chessboard corner `id`.
  cv::Point2d CornerOnScreen(int id) const;
};

struct CharucoDetection {
  std::vector<int> ids;
  std::vector<cv::Point2d> camera_px;  // our convention: pixel centres at +0.5
};

// Detects the board in a camera image (CV_8UC1 or CV_16UC1, any exposure) with sub-pixel
// corners; fewer than 4 corners gives an empty detection.
CharucoDetection DetectCharuco(const cv::Mat& image, const CharucoPattern& pattern);

enum class Axis { kX, kY };

struct PhaseShiftOptions {
  int steps = 8;                 // N ≥ 3
  double fine_period_px = 16.0;  // finest period, screen pixels
  double period_ratio = 8.0;     // largest ratio between consecutive periods
  // With a prior (a coarse camera → screen map, e.g. from ChArUco corners) the sequence is two
  // periods only: fine · prior_period_ratio and fine; the prior must be within half the first.
  double prior_period_ratio = 4.0;
  // Camera pixels whose fine modulation is below this fraction of the image's 99th
  // percentile modulation are left undecoded (off the screen, in the dark).
  double min_modulation_fraction = 0.2;

  void Check() const;  // throws InputError
};

// Periods for a screen extent (pixels), coarsest first; without a prior the coarsest exceeds
// the extent.
std::vector<double> PhaseShiftPeriods(double extent_px,
                                      const PhaseShiftOptions& options,
                                      bool with_prior = false);
// The screen offset of an axis's coarsest period (so that the screen lies inside one period).
double PhaseShiftOffset(double extent_px);

// Frame k of the sequence for a period along an axis: drive levels as a CV_16UC1 screen image.
cv::Mat PhaseShiftFrame(cv::Size screen_size, Axis axis, double period_px, int step, int steps);

// Decodes the camera images of one axis: frames[p][k] is period p (coarsest first), step k,
// each a single-channel image (any depth; averaged frames may be CV_32FC1). Returns the screen
// coordinate per camera pixel (CV_32FC1, NaN where undecoded), in screen pixels. With a
// `prior` (CV_32FC1 screen coordinate per camera pixel) the frames are those of
// PhaseShiftPeriods(…, true) and the prior gives the first fringe order.
cv::Mat DecodePhaseShift(const std::vector<std::vector<cv::Mat>>& frames,
                         double extent_px,
                         const PhaseShiftOptions& options,
                         const cv::Mat& prior = cv::Mat());

}  // namespace celestim
