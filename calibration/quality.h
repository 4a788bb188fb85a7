// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Quality gates of a calibration: the thresholds below which a calibration is not fit to run a
// bench on, and the plain-language verdict. Defaults come from the documented test bench
// (docs/calibration.md, "Validation"): there every residual is below 0.02 px, the board covers
// most of the camera's view and the response rises over the whole drive range, so the gates sit
// an order of magnitude above what a sound bench reaches and well below what a broken one gives
// (a half-seen board: RMS 3 px, parametric 14 px).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibration/geometric.h"
#include "calibration/photometric.h"

namespace celestim {

struct CalibrationGates {
  double max_bench_rms_px = 0.25;      // bench adjustment over all views (intrinsics_rms_px)
  double max_parametric_rms_px = 0.5;  // parametric model vs the home view's phase samples
  double max_parametric_max_px = 2.0;
  double max_dense_rms_px = 0.5;     // dense map vs the ChArUco corners (detector ~0.1 px)
  double min_corner_coverage = 0.3;  // hull of the home view's corners / camera image area
  double min_contrast_dn = 16;       // photometric: white − black at the centre
  double min_flat_floor = 0.2;       // darkest field pixel / brightest, after vignetting
  // Largest fall of the normalised response between two successive drive levels: a response
  // that falls is saturated, clipped or not looking at the screen.
  double max_response_fall = 0.02;
  // Throws InputError naming the gate when a threshold is not a finite number in its range.
  void Check() const;
};

// One gate's outcome: its name, the value measured, the threshold, and whether it passed.
struct GateResult {
  std::string name;  // e.g. "parametric_rms_px"
  double value = 0;
  double threshold = 0;
  bool at_most = true;  // the value must be ≤ the threshold (else ≥)
  bool passed = true;
  std::string meaning;  // what a failure says about the bench, in plain words
};

struct QualityVerdict {
  std::vector<GateResult> gates;
  bool passed() const;
  std::vector<std::string> Failures() const;  // "parametric_rms_px 14.3 > 0.5: …"
  // Lines a person reads: every gate with its value, threshold and verdict.
  std::string Describe() const;
};

// The fraction of the camera image inside the convex hull of the home view's ChArUco corners.
double CornerCoverage(const GeometricCalibration& calibration);

QualityVerdict CheckGeometricQuality(const GeometricCalibration& calibration,
                                     const CalibrationGates& gates);
QualityVerdict CheckPhotometricQuality(const PhotometricCalibration& calibration,
                                       const CalibrationGates& gates);

}  // namespace celestim
