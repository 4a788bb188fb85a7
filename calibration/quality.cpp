// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "calibration/quality.h"

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"

namespace celestim {
namespace {

GateResult AtMost(std::string name, double value, double threshold, std::string meaning) {
  return {std::move(name),
          value,
          threshold,
          true,
          std::isfinite(value) && value <= threshold,
          std::move(meaning)};
}

GateResult AtLeast(std::string name, double value, double threshold, std::string meaning) {
  return {std::move(name),
          value,
          threshold,
          false,
          std::isfinite(value) && value >= threshold,
          std::move(meaning)};
}

std::string Line(const GateResult& g) {
  char text[256];
  std::snprintf(text,
                sizeof(text),
                "%s %.4g %s %.4g",
                g.name.c_str(),
                g.value,
                g.passed ? (g.at_most ? "<=" : ">=") : (g.at_most ? ">" : "<"),
                g.threshold);
  return text;
}

void CheckThreshold(const char* name, double value, double low, double high) {
  if (!(std::isfinite(value) && value >= low && value <= high)) {
    throw InputError("calibration gate " + std::string(name) + " " + std::to_string(value) +
                     ": must be in [" + std::to_string(low) + ", " + std::to_string(high) + "]");
  }
}

}  // namespace

void CalibrationGates::Check() const {
  CheckThreshold("max_bench_rms_px", max_bench_rms_px, 0, 1e3);
  CheckThreshold("max_parametric_rms_px", max_parametric_rms_px, 0, 1e3);
  CheckThreshold("max_parametric_max_px", max_parametric_max_px, 0, 1e3);
  CheckThreshold("max_dense_rms_px", max_dense_rms_px, 0, 1e3);
  CheckThreshold("min_corner_coverage", min_corner_coverage, 0, 1);
  CheckThreshold("min_contrast_dn", min_contrast_dn, 0, 1e6);
  CheckThreshold("min_flat_floor", min_flat_floor, 0, 1);
  CheckThreshold("max_response_fall", max_response_fall, 0, 1);
}

bool QualityVerdict::passed() const {
  for (const GateResult& g : gates) {
    if (!g.passed) return false;
  }
  return true;
}

std::vector<std::string> QualityVerdict::Failures() const {
  std::vector<std::string> failures;
  for (const GateResult& g : gates) {
    if (!g.passed) failures.push_back(Line(g) + ": " + g.meaning);
  }
  return failures;
}

std::string QualityVerdict::Describe() const {
  std::string text;
  for (const GateResult& g : gates) {
    text += "  " + std::string(g.passed ? "pass  " : "FAIL  ") + Line(g) +
            (g.passed ? "" : ": " + g.meaning) + "\n";
  }
  return text;
}

double CornerCoverage(const GeometricCalibration& c) {
  const double area = static_cast<double>(c.camera.width()) * c.camera.height();
  if (c.corners_camera_px.size() < 3 || !(area > 0)) return 0;
  std::vector<cv::Point2f> points;
  for (const cv::Point2d& p : c.corners_camera_px) points.emplace_back(p);
  std::vector<cv::Point2f> hull;
  cv::convexHull(points, hull);
  return cv::contourArea(hull) / area;
}

QualityVerdict CheckGeometricQuality(const GeometricCalibration& c, const CalibrationGates& gates) {
  gates.Check();
  QualityVerdict v;
  v.gates.push_back(AtMost("bench_rms_px",
                           c.intrinsics_rms_px,
                           gates.max_bench_rms_px,
                           "the bench model does not explain the views: the camera moved during "
                           "the views, or the patterns were misread"));
  v.gates.push_back(AtMost("parametric_rms_px",
                           c.parametric_residuals.rms_px,
                           gates.max_parametric_rms_px,
                           "the screen -> camera model misses the measured map: markers and "
                           "pre-warp would land in the wrong camera pixels"));
  v.gates.push_back(AtMost("parametric_max_px",
                           c.parametric_residuals.max_px,
                           gates.max_parametric_max_px,
                           "part of the view is mapped badly (a corner of the field, a reflection, "
                           "a region the camera does not see)"));
  v.gates.push_back(AtMost("dense_rms_px",
                           c.dense_residuals.rms_px,
                           gates.max_dense_rms_px,
                           "the dense map disagrees with the ChArUco corners: the phase patterns "
                           "were decoded wrongly"));
  v.gates.push_back(AtLeast("corner_coverage",
                            CornerCoverage(c),
                            gates.min_corner_coverage,
                            "the ChArUco board was seen over too small a part of the camera's view "
                            "(focus, exposure, or a screen smaller than the view): the model is "
                            "extrapolated elsewhere"));
  return v;
}

QualityVerdict CheckPhotometricQuality(const PhotometricCalibration& p,
                                       const CalibrationGates& gates) {
  gates.Check();
  QualityVerdict v;
  v.gates.push_back(AtLeast("contrast_dn",
                            p.white_minus_black_dn,
                            gates.min_contrast_dn,
                            "white and black differ by too few camera levels: exposure too short, "
                            "the screen off, or the camera not looking at it"));
  v.gates.push_back(AtLeast("flat_floor",
                            p.flat_floor,
                            gates.min_flat_floor,
                            "part of the field is much darker than its centre (vignetting, a "
                            "screen edge in view): the flat-field correction would amplify noise"));
  double fall = 0;
  for (std::size_t i = 1; i < p.response.size(); ++i) {
    fall = std::max(fall, p.response[i - 1] - p.response[i]);
  }
  v.gates.push_back(AtMost("response_fall",
                           fall,
                           gates.max_response_fall,
                           "the camera's response falls as the drive rises: saturated or clipped "
                           "(lower the exposure or the gain)"));
  return v;
}

}  // namespace celestim
