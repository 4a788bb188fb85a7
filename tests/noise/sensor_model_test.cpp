// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/sensor_model.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <vector>

#include "core/errors.h"
#include "noise/random_variates.h"

namespace celestim {
namespace {

constexpr int kSide = 512;
constexpr double kPixels = double(kSide) * kSide;

EmvaSensorOptions DatasheetCamera() {
  EmvaSensorOptions o;
  o.gain_dn_per_e = 0.25;
  o.dark_noise_e = 6;
  o.dark_offset_dn = 64;
  o.dark_current_e_per_s = 200;
  o.exposure_s = 0.05;  // 10 e⁻ of dark charge
  o.full_well_e = 20000;
  o.bit_depth = 14;  // 64 + 0.25 · 20000 = 5064 DN < 16383: the full well saturates first
  o.prnu_percent = 1;
  o.dsnu_e = 3;
  o.camera_seed = 1288;
  return o;
}

cv::Mat Flat(double electrons, int side = kSide) {
  return cv::Mat(side, side, CV_32FC1, cv::Scalar(electrons));
}

// EMVA 1288 pair statistics: mean of both frames, temporal variance var(A − B)/2 (the fixed
// patterns cancel in the difference).
struct PairStats {
  double mean_dn = 0;
  double temporal_variance_dn2 = 0;
};

PairStats MeasurePair(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat a64, b64;
  a.convertTo(a64, CV_64F);
  b.convertTo(b64, CV_64F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a64 - b64, mean, stddev);
  PairStats s;
  s.mean_dn = 0.5 * (cv::mean(a64)[0] + cv::mean(b64)[0]);
  s.temporal_variance_dn2 = 0.5 * stddev[0] * stddev[0];
  return s;
}

PairStats MeasureLevel(double electrons, const EmvaSensorOptions& o, std::uint64_t frame) {
  const SensorFixedPatterns patterns = MakeSensorFixedPatterns({kSide, kSide}, o);
  return MeasurePair(SimulateSensorFrame(Flat(electrons), o, patterns, 2 * frame),
                     SimulateSensorFrame(Flat(electrons), o, patterns, 2 * frame + 1));
}

TEST(EmvaSensor, PhotonTransferCurveGivesGainAndDarkNoise) {
  const EmvaSensorOptions o = DatasheetCamera();
  const PairStats dark = MeasureLevel(0, o, 0);
  // Dark noise: K²(σ_d² + μ_I t) + 1/12 (quantisation), and dark mean μ_y,0 + K μ_I t.
  const double dark_variance_truth =
      o.gain_dn_per_e * o.gain_dn_per_e * (o.dark_noise_e * o.dark_noise_e + 10) + 1.0 / 12;
  EXPECT_NEAR(dark.temporal_variance_dn2, dark_variance_truth, 0.02 * dark_variance_truth);
  EXPECT_NEAR(dark.mean_dn, 64 + 0.25 * 10, 0.05);

  // Light levels up to 60 % of the full well; least-squares line of the dark-subtracted
  // variance against the dark-subtracted mean.
  std::vector<double> x, y;
  for (int level = 1; level <= 8; ++level) {
    const PairStats s = MeasureLevel(1500.0 * level, o, level);
    x.push_back(s.mean_dn - dark.mean_dn);
    y.push_back(s.temporal_variance_dn2 - dark.temporal_variance_dn2);
  }
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(slope, o.gain_dn_per_e, 0.02 * o.gain_dn_per_e);
  // The mean response is linear with slope K (PRNU averages out).
  EXPECT_NEAR(x.back() / (1500.0 * 8), o.gain_dn_per_e, 0.01 * o.gain_dn_per_e);
}

TEST(EmvaSensor, PhotonTransferHoldsAcrossThePoissonNormalThreshold) {
  // Shot noise is exact Poisson below kPoissonNormalThreshold electrons and a rounded normal from
  // there: the temporal variance must follow K²(μ_e + μ_I t + σ_d²) + 1/12 on both sides, and
  // the photon-transfer slope must stay K.
  const EmvaSensorOptions o = DatasheetCamera();
  const double dark_e = o.dark_current_e_per_s * o.exposure_s;
  const double k2 = o.gain_dn_per_e * o.gain_dn_per_e;
  std::vector<double> x, y;
  std::uint64_t frame = 20;
  for (const double total_e : {0.4 * kPoissonNormalThreshold,
                               0.7 * kPoissonNormalThreshold,
                               kPoissonNormalThreshold - 5,
                               kPoissonNormalThreshold + 5,
                               1.3 * kPoissonNormalThreshold,
                               2 * kPoissonNormalThreshold}) {
    const PairStats s = MeasureLevel(total_e - dark_e, o, frame++);
    const double truth = k2 * (total_e + o.dark_noise_e * o.dark_noise_e) + 1.0 / 12;
    EXPECT_NEAR(s.temporal_variance_dn2, truth, 0.02 * truth) << total_e;
    x.push_back(s.mean_dn);
    y.push_back(s.temporal_variance_dn2);
  }
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(slope, o.gain_dn_per_e, 0.02 * o.gain_dn_per_e);
}

TEST(EmvaSensor, SaturatesAtFullWell) {
  EmvaSensorOptions o = DatasheetCamera();
  o.prnu_percent = 0;
  o.dsnu_e = 0;
  const PairStats twice = MeasureLevel(2 * o.full_well_e, o, 100);
  const PairStats four = MeasureLevel(4 * o.full_well_e, o, 200);
  const double saturated = o.dark_offset_dn + o.gain_dn_per_e * o.full_well_e;
  const double read_variance = o.gain_dn_per_e * o.gain_dn_per_e * o.dark_noise_e * o.dark_noise_e;
  // Five standard errors of a mean of read noise over the frame pair.
  const double tolerance = 5 * std::sqrt((read_variance + 1.0 / 12) / (2 * kPixels));
  EXPECT_NEAR(twice.mean_dn, saturated, tolerance);
  EXPECT_NEAR(four.mean_dn, saturated, tolerance);
  // No shot noise left once the well is full: only read noise and quantisation.
  EXPECT_NEAR(twice.temporal_variance_dn2, read_variance + 1.0 / 12, 0.03 * read_variance);

  // The ADC saturates when K · full well exceeds its range.
  o.gain_dn_per_e = 1;
  o.bit_depth = 12;
  const cv::Mat frame = SimulateSensorFrame(Flat(30000, 64), o, 1);
  ASSERT_EQ(frame.type(), CV_16UC1);
  EXPECT_EQ(cv::countNonZero(frame != 4095), 0);
  o.bit_depth = 8;
  EXPECT_EQ(SimulateSensorFrame(Flat(30000, 64), o, 1).type(), CV_8UC1);
}

TEST(EmvaSensor, FixedPatternsDependOnCameraSeedOnly) {
  EmvaSensorOptions o = DatasheetCamera();
  o.prnu_percent = 5;
  o.dsnu_e = 20;
  const SensorFixedPatterns a = MakeSensorFixedPatterns({256, 256}, o);
  const SensorFixedPatterns b = MakeSensorFixedPatterns({256, 256}, o);
  EXPECT_EQ(cv::norm(a.gain, b.gain, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.offset_e, b.offset_e, cv::NORM_INF), 0.0);
  // A pixel's pattern value does not depend on the sensor size.
  const SensorFixedPatterns wide = MakeSensorFixedPatterns({300, 280}, o);
  EXPECT_EQ(cv::norm(a.gain, wide.gain(cv::Rect(0, 0, 256, 256)), cv::NORM_INF), 0.0);
  // Their spread is the datasheet's PRNU and DSNU.
  cv::Scalar mean, stddev;
  cv::meanStdDev(a.gain, mean, stddev);
  const double n = 256.0 * 256;
  EXPECT_NEAR(mean[0], 1.0, 5 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(stddev[0], 0.05, 5 * 0.05 / std::sqrt(2 * n));
  cv::meanStdDev(a.offset_e, mean, stddev);
  EXPECT_NEAR(stddev[0], 20, 5 * 20 / std::sqrt(2 * n));
  o.camera_seed += 1;
  EXPECT_GT(cv::norm(a.gain, MakeSensorFixedPatterns({256, 256}, o).gain, cv::NORM_INF), 0.1);
}

TEST(EmvaSensor, FramesOfOneCameraShareTheirPatterns) {
  EmvaSensorOptions o = DatasheetCamera();
  o.prnu_percent = 5;  // 500 e⁻ of pattern at 10000 e⁻, against 100 e⁻ of shot noise
  const cv::Mat electrons = Flat(10000, 256);
  const cv::Mat a = SimulateSensorFrame(electrons, o, 1);
  const cv::Mat b = SimulateSensorFrame(electrons, o, 2);
  EmvaSensorOptions other = o;
  other.camera_seed += 1;
  const cv::Mat c = SimulateSensorFrame(electrons, other, 2);
  const double k2 = o.gain_dn_per_e * o.gain_dn_per_e;
  const double temporal = k2 * (10000 + 10 + 36 + 9 + 9) + 1.0 / 12;  // shot, dark, read, DSNU ≈ 0
  // Same camera: the difference holds temporal noise only.
  const PairStats same = MeasurePair(a, b);
  EXPECT_NEAR(same.temporal_variance_dn2, k2 * (10000 + 10 + 36) + 1.0 / 12, 0.03 * temporal);
  // Another camera: both PRNU patterns (and DSNU) appear in the difference.
  const PairStats different = MeasurePair(a, c);
  const double with_patterns = k2 * (10000 + 10 + 36 + 500.0 * 500 + 9) + 1.0 / 12;
  EXPECT_NEAR(different.temporal_variance_dn2, with_patterns, 0.05 * with_patterns);
}

TEST(EmvaSensor, PhotonInputUsesQuantumEfficiency) {
  EmvaSensorOptions o = DatasheetCamera();
  o.input_unit = EmvaSensorOptions::InputUnit::kPhotons;
  o.quantum_efficiency = 0.5;
  o.prnu_percent = 0;
  const PairStats s = MeasureLevel(8000, o, 300);
  const double expected = o.dark_offset_dn + o.gain_dn_per_e * (0.5 * 8000 + 10);
  EXPECT_NEAR(s.mean_dn, expected, 5 * std::sqrt(0.0625 * 4100 / (2 * kPixels)) + 0.02);
}

TEST(EmvaSensor, DeterministicOnAnyThreadCount) {
  const EmvaSensorOptions o = DatasheetCamera();
  cv::Mat electrons(200, 300, CV_32FC1);
  cv::randu(electrons, 0, 30000);
  cv::Mat one, two;
  tbb::task_arena(1).execute([&] { one = SimulateSensorFrame(electrons, o, 5); });
  tbb::task_arena(2).execute([&] { two = SimulateSensorFrame(electrons, o, 5); });
  EXPECT_EQ(cv::norm(one, two, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(one, SimulateSensorFrame(electrons, o, 6), cv::NORM_INF), 0.0);
}

TEST(EmvaSensor, RejectsBadInputAndOptions) {
  const EmvaSensorOptions o = DatasheetCamera();
  EXPECT_THROW(SimulateSensorFrame(cv::Mat(8, 8, CV_8UC1, cv::Scalar(1)), o, 1), InputError);
  cv::Mat bad = Flat(5, 8);
  bad.at<float>(2, 2) = std::nanf("");
  EXPECT_THROW(SimulateSensorFrame(bad, o, 1), InputError);
  EmvaSensorOptions wrong = o;
  wrong.bit_depth = 17;
  EXPECT_THROW(SimulateSensorFrame(Flat(5, 8), wrong, 1), InputError);
  wrong = o;
  wrong.gain_dn_per_e = 0;
  EXPECT_THROW(wrong.Check(), InputError);
}

}  // namespace
}  // namespace celestim
