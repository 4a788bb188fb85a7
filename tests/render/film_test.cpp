// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The film: radiance → (electrons) → digital numbers, saturating at full scale however far a
// pixel is overexposed, at every bit depth, with and without a sensor.

#include "render/film.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "render/radiometry.h"

namespace celestim {
namespace {

// A row of radiances from far below to far above `full_scale` (up to 10¹² × full scale, where a
// conversion through int32 wraps), with NaN and a negative value.
cv::Mat RadianceRamp(double full_scale) {
  std::vector<float> values = {-1.0f, 0.0f, std::nanf("")};
  for (double f = 1e-3; f <= 1e12; f *= 3.7) values.push_back(static_cast<float>(f * full_scale));
  return cv::Mat(values, true).reshape(1, 1);
}

void ExpectSaturatesNeverWraps(const cv::Mat& value,
                               const cv::Mat& dn,
                               double full_scale,
                               int bits) {
  const double max_dn = std::ldexp(1.0, bits) - 1.0;
  ASSERT_EQ(dn.depth(), bits <= 8 ? CV_8U : CV_16U);
  cv::Mat dn_double;
  dn.convertTo(dn_double, CV_64F);
  for (int i = 0; i < value.cols; ++i) {
    const double v = value.at<float>(i);
    const double got = dn_double.at<double>(i);
    if (std::isnan(v) || v <= 0) {
      EXPECT_EQ(got, 0.0) << "value " << v;
    } else if (v >= full_scale) {
      EXPECT_EQ(got, max_dn) << bits << " bits, " << v / full_scale << " × full scale";
    } else {
      EXPECT_NEAR(got, v / full_scale * max_dn, 0.5 + 1e-9) << bits << " bits, value " << v;
    }
  }
}

TEST(Film, OverexposedPixelsAreFullScaleAtEveryBitDepth) {
  for (const double full_scale : {1e-9, 1.0, 1e6}) {
    SceneDesc scene;
    scene.image.radiance_full_scale_W_m2_sr = full_scale;
    const cv::Mat radiance = RadianceRamp(full_scale);
    for (const int bits : {8, 12, 16}) {
      const Film film(scene, bits);
      EXPECT_FALSE(film.has_sensor());
      EXPECT_TRUE(film.Electrons(radiance).empty());
      ExpectSaturatesNeverWraps(radiance, film.Digital(radiance), full_scale, bits);
    }
  }
}

TEST(Film, SensorSaturatesAtFullWell) {
  const cv::Mat radiance = RadianceRamp(1.0);
  SceneDesc scene;
  scene.camera = CameraModel(radiance.cols, 1, 1000, 1000, 0.5 * radiance.cols, 0.5);
  scene.sensor = SensorDesc{};
  scene.sensor->full_well_e = 1000;
  for (const int bits : {8, 12, 16}) {
    const Film film(scene, bits);
    const cv::Mat electrons = film.Electrons(radiance);
    ASSERT_EQ(electrons.size(), radiance.size());
    // The electrons are the radiometry's (an independent conversion), and the DN follow them.
    EXPECT_EQ(
        cv::norm(
            electrons, ElectronsFromRadiance(radiance, scene.camera, *scene.sensor), cv::NORM_INF),
        0.0);
    ExpectSaturatesNeverWraps(electrons, film.Digital(radiance), 1000.0, bits);
  }
}

TEST(Film, RefusesBitDepthsOutsideOneToSixteen) {
  const SceneDesc scene;
  EXPECT_THROW(Film(scene, 0), InputError);
  EXPECT_THROW(Film(scene, 17), InputError);
}

}  // namespace
}  // namespace celestim
