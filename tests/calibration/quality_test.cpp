// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// The calibration quality gates on calibrations whose numbers are set by hand: a sound bench's,
// and the half-seen board of a display smaller than the camera expects (RMS 3.1 px, parametric
// 14.3 px, 9 corners in one corner of the view).
#include "calibration/quality.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"

namespace celestim {
namespace {

GeometricCalibration Calibration(double bench_rms_px,
                                 double parametric_rms_px,
                                 double parametric_max_px,
                                 double corner_extent_px) {
  GeometricCalibration c;
  c.camera = CameraModel(400, 200, 500, 500, 200, 100);
  c.intrinsics_rms_px = bench_rms_px;
  c.parametric_residuals = {parametric_rms_px, parametric_max_px, 1000};
  c.dense_residuals = {0.1, 0.2, 49};
  // Corners on a square grid from (0, 0) to (extent, extent/2).
  for (int i = 0; i <= 6; ++i) {
    for (int j = 0; j <= 6; ++j) {
      c.corners_camera_px.push_back({corner_extent_px * i / 6, 0.5 * corner_extent_px * j / 6});
      c.corners_screen_px.push_back({10.0 * i, 10.0 * j});
    }
  }
  return c;
}

TEST(CalibrationQuality, CornerCoverageIsTheHullOverTheImage) {
  // The hull is extent × extent/2 over 400 × 200.
  EXPECT_NEAR(CornerCoverage(Calibration(0, 0, 0, 400)), 1.0, 1e-9);
  EXPECT_NEAR(CornerCoverage(Calibration(0, 0, 0, 200)), 0.25, 1e-9);
  GeometricCalibration none = Calibration(0, 0, 0, 400);
  none.corners_camera_px.resize(2);
  EXPECT_EQ(CornerCoverage(none), 0.0);
}

TEST(CalibrationQuality, ASoundBenchPassesEveryGate) {
  const QualityVerdict v = CheckGeometricQuality(Calibration(0.013, 0.014, 0.04, 380), {});
  EXPECT_TRUE(v.passed()) << v.Describe();
  EXPECT_TRUE(v.Failures().empty());
  EXPECT_EQ(v.gates.size(), 5u);
}

TEST(CalibrationQuality, AHalfSeenBoardFailsWithPlainReasons) {
  const QualityVerdict v = CheckGeometricQuality(Calibration(3.1, 14.3, 40, 120), {});
  EXPECT_FALSE(v.passed());
  const std::vector<std::string> failures = v.Failures();
  ASSERT_EQ(failures.size(), 4u) << v.Describe();  // bench RMS, parametric RMS and max, coverage
  EXPECT_EQ(failures[0].rfind("bench_rms_px 3.1 > 0.25: ", 0), 0u) << failures[0];
  EXPECT_EQ(failures[1].rfind("parametric_rms_px 14.3 > 0.5: ", 0), 0u) << failures[1];
  EXPECT_NE(failures[3].find("corner_coverage 0.09 < 0.3"), std::string::npos) << failures[3];
  EXPECT_NE(v.Describe().find("pass  dense_rms_px 0.1 <= 0.5"), std::string::npos) << v.Describe();
  // A NaN residual (a fit that failed) never passes.
  EXPECT_FALSE(CheckGeometricQuality(Calibration(std::nan(""), 0, 0, 380), {}).passed());
}

TEST(CalibrationQuality, PhotometricGatesCatchAFlatOrFallingResponse) {
  PhotometricCalibration p;
  p.drive_levels = {0, 0.5, 1};
  p.response = {0, 0.5, 1};
  p.white_minus_black_dn = 4000;
  p.flat_floor = 0.9;
  EXPECT_TRUE(CheckPhotometricQuality(p, {}).passed());
  p.response = {0, 1, 0.9};  // saturated, then falling
  p.white_minus_black_dn = 3;
  const std::vector<std::string> failures = CheckPhotometricQuality(p, {}).Failures();
  ASSERT_EQ(failures.size(), 2u);
  EXPECT_EQ(failures[0].rfind("contrast_dn 3 < 16", 0), 0u) << failures[0];
  EXPECT_EQ(failures[1].rfind("response_fall 0.1 > 0.02", 0), 0u) << failures[1];
}

TEST(CalibrationQuality, GatesOutOfRangeAreRefusedByName) {
  CalibrationGates gates;
  gates.min_corner_coverage = 1.5;
  try {
    gates.Check();
    FAIL() << "accepted a coverage of 1.5";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("min_corner_coverage"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace celestim
