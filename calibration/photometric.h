// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Photometric calibration of the bench (docs/calibration.md). Uniform drive levels d_i are
// shown and grabbed (averaged); per camera pixel the black frame B = DN(d = 0) and the white
// frame W = DN(d = 1) give the flat field F = smooth(W − B) / max; over the central region the
// normalised response T(d) = (DN(d) − B) / (W − B) is the screen's transfer curve (with the
// camera's linear response). The display LUT is T⁻¹ (monotone interpolation of the samples),
// and a per-pixel gain F_floor / F (≤ 1, applied by the pre-warp at the screen pixel that a
// camera pixel sees) flattens the field, so that
//     (DN − B) / dn_per_level = rendered level,   dn_per_level = F_floor · mean(W − B)_centre.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "camera_drivers/camera.h"
#include "display/display.h"
#include "display/presentation.h"

namespace celestim {

struct PhotometricOptions {
  int levels = 17;               // drive levels from 0 to 1, ≥ 3
  int frames_per_level = 4;      // grabs averaged per level
  int settle_frames = 0;         // grabs discarded after each Show
  double flat_smoothing_px = 3;  // Gaussian σ of the flat field, camera pixels (0: none)
  // Camera pixels whose white − black is below this fraction of the maximum are not in the
  // field (off the screen; the field is then eroded by 2 + 3 σ of the smoothing); the floor
  // is this percentile of the flat inside the field (0: its minimum, every pixel corrected).
  double field_threshold = 0.5;
  double floor_percentile = 0.0;
  int lut_entries = 4096;
  bool progress = true;

  void Check() const;
};

struct PhotometricCalibration {
  std::vector<double> drive_levels;  // shown, 0 … 1
  std::vector<double> response;      // T(d), normalised (0 at d = 0, 1 at d = 1)
  IntensityLut lut;                  // rendered level → drive level
  cv::Mat black_dn;                  // CV_32FC1, camera size
  cv::Mat flat;                      // CV_32FC1, camera size, max 1; 0 outside the field
  double white_minus_black_dn = 0;   // centre mean of W − B
  double flat_floor = 1;             // the flat the gain brings every field pixel down to
  double dn_per_level = 0;           // DN above black per unit of corrected rendered level

  // Gain for a camera pixel (1 outside the field).
  double GainAt(double camera_x_px, double camera_y_px) const;
  // Camera frame → rendered level: (DN − B) / dn_per_level (CV_32FC1).
  cv::Mat ToRenderedLevel(const cv::Mat& frame) const;
};

// Runs the gray-level sequence (display LUT cleared during the run).
PhotometricCalibration CalibratePhotometry(Display& display,
                                           Camera& camera,
                                           const PhotometricOptions& options);

// The fit from measured frames (averaged DN, CV_32FC1), for tests and benches.
PhotometricCalibration FitPhotometry(const std::vector<double>& drive_levels,
                                     const std::vector<cv::Mat>& frames,
                                     const PhotometricOptions& options);

// Linearity of (rendered level, measured level) pairs: the straight line through them by least
// squares, and the largest deviation from it (same unit as the levels).
struct LinearityFit {
  double slope = 0;
  double intercept = 0;
  double max_deviation = 0;
};
LinearityFit FitLine(const std::vector<double>& x, const std::vector<double>& y);

// PNG plot of the response curve (samples and the LUT's inverse).
void WriteResponsePlot(const std::string& path, const PhotometricCalibration& calibration);

}  // namespace celestim
