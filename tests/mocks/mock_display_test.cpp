// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mocks/mock_display.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "display/frame_marker.h"

namespace celestim {
namespace {

MockDisplayOptions Small() {
  MockDisplayOptions o;
  o.width_px = 64;
  o.height_px = 48;
  return o;
}

TEST(MockDisplay, EmitsThroughTheGainOffsetGammaModel) {
  MockDisplayOptions o = Small();
  o.gamma = 2.4;
  o.black_luminance_cd_m2 = 0.5;
  o.peak_luminance_cd_m2 = 400;
  o.luminous_efficacy_lm_per_w = 200;
  const MockDisplay d(o);
  EXPECT_DOUBLE_EQ(d.PixelLuminance(0), 0.5);
  EXPECT_DOUBLE_EQ(d.PixelLuminance(255), 400);
  EXPECT_NEAR(d.PixelLuminance(128), 0.5 + 399.5 * std::pow(128 / 255.0, 2.4), 1e-9);
  EXPECT_DOUBLE_EQ(d.PixelRadiance(255), 2.0);  // 400 cd/m² / 200 lm/W
  // Before any frame the screen shows the background (black level).
  EXPECT_NEAR(cv::mean(d.radiance())[0], 0.5 / 200, 1e-9);
}

TEST(MockDisplay, ShowsTheSameDriveCodesAsTheReference) {
  MockDisplayOptions o = Small();
  o.bit_depth = 10;
  o.presentation.centered = false;
  o.presentation.offset_x_px = 3;
  o.presentation.offset_y_px = 2;
  MockDisplay d(o);
  cv::Mat image(7, 9, CV_16UC1);
  cv::randu(image, 0, 65536);
  d.Show(image, 5);
  const cv::Mat& codes = d.codes();
  for (int y = 0; y < 7; ++y) {
    for (int x = 0; x < 9; ++x) {
      const double v = image.at<std::uint16_t>(y, x);
      EXPECT_EQ(codes.at<std::uint16_t>(y + 2, x + 3), std::floor(v * 1023 / 65535 + 0.5));
    }
  }
  EXPECT_EQ(codes.at<std::uint16_t>(0, 0), 0);
  EXPECT_EQ(cv::countNonZero(d.LastFrame() != codes), 0);
}

TEST(MockDisplay, FillFactorMakesAScreenDoorAndKeepsThePixelMean) {
  MockDisplayOptions o = Small();
  o.fill_factor = 0.25;  // aperture: the central half of the pixel along each axis
  o.oversampling = 4;
  o.gamma = 1.0;
  o.black_luminance_cd_m2 = 0;
  o.peak_luminance_cd_m2 = 255;
  o.luminous_efficacy_lm_per_w = 1;
  MockDisplay d(o);
  const cv::Mat white(48, 64, CV_8UC1, cv::Scalar(255));
  d.Show(white, 0);
  const cv::Mat& r = d.radiance();
  ASSERT_EQ(r.size(), cv::Size(256, 192));
  EXPECT_DOUBLE_EQ(d.sample_pitch_um(), 44.1 / 4);
  // Inside the aperture the radiance is the pixel mean / fill factor; the border samples are dark.
  EXPECT_FLOAT_EQ(r.at<float>(1, 1), 255 * 4);
  EXPECT_FLOAT_EQ(r.at<float>(2, 2), 255 * 4);
  EXPECT_FLOAT_EQ(r.at<float>(0, 1), 0);
  EXPECT_FLOAT_EQ(r.at<float>(3, 3), 0);
  // Every pixel's samples average to the photometer value.
  cv::Mat mean;
  cv::resize(r, mean, cv::Size(64, 48), 0, 0, cv::INTER_AREA);
  double lo = 0, hi = 0;
  cv::minMaxLoc(mean, &lo, &hi);
  EXPECT_NEAR(lo, 255, 1e-3);
  EXPECT_NEAR(hi, 255, 1e-3);
  EXPECT_DOUBLE_EQ(d.RadianceAt(10.5, 20.5), 255 * 4);
  EXPECT_DOUBLE_EQ(d.RadianceAt(10.05, 20.5), 0);
  EXPECT_DOUBLE_EQ(d.RadianceAt(-1, 0), 0);

  // A fill factor that does not fall on sample edges: coverage is exact, the mean still holds.
  o.fill_factor = 0.6;
  o.oversampling = 3;
  MockDisplay e(o);
  e.Show(white, 0);
  cv::resize(e.radiance(), mean, cv::Size(64, 48), 0, 0, cv::INTER_AREA);
  cv::minMaxLoc(mean, &lo, &hi);
  EXPECT_NEAR(lo, 255, 1e-3);
  EXPECT_NEAR(hi, 255, 1e-3);
}

TEST(MockDisplay, ACameraViewOfTheScreenReadsTheFrameMarker) {
  MockDisplayOptions o;
  o.width_px = 400;
  o.height_px = 300;
  o.oversampling = 2;
  o.presentation.markers.enabled = true;
  o.presentation.markers.cell_px = 5;
  o.presentation.markers.corner = Corner::kTopRight;
  MockDisplay d(o);
  cv::Mat image(300, 400, CV_8UC1);
  cv::randu(image, 0, 256);
  for (std::uint32_t id = 70; id < 80; ++id) {
    d.Show(image, id);
    // A camera at 1.45 screen pixels per camera pixel, area-integrating.
    cv::Mat camera;
    cv::resize(d.radiance(), camera, cv::Size(), 1 / (1.45 * 2), 1 / (1.45 * 2), cv::INTER_AREA);
    const double s = static_cast<double>(camera.cols) / o.width_px;
    const cv::Rect patch = MarkerRect(d.size(), o.presentation.markers);
    const MarkerDecodeResult r = DecodeFrameMarker(
        camera, cv::Rect2d(patch.x * s, patch.y * s, patch.width * s, patch.height * s));
    ASSERT_TRUE(r.ok()) << r.Describe();
    EXPECT_EQ(r.frame_id, id);
  }
}

TEST(MockDisplay, PresentsOnASimulatedVsyncClock) {
  MockDisplayOptions o = Small();
  o.refresh_hz = 50;
  MockDisplay d(o);
  const cv::Mat image(4, 4, CV_8UC1, cv::Scalar(7));
  const PresentTiming a = d.Show(image, 0);
  const PresentTiming b = d.Show(image, 1);
  EXPECT_EQ(a.clock, PresentClock::kSimulated);
  EXPECT_DOUBLE_EQ(a.presented_s, 0.02);
  EXPECT_TRUE(std::isnan(a.interval_s));
  EXPECT_DOUBLE_EQ(b.presented_s, 0.04);
  EXPECT_NEAR(b.interval_s, 0.02, 1e-12);
  EXPECT_EQ(b.vblank_count, 2);
  EXPECT_TRUE(d.Hold(0.05));  // to 0.09 s: the next frame goes out at the 0.10 s vblank
  const PresentTiming c = d.Show(image, 2);
  EXPECT_NEAR(c.presented_s, 0.10, 1e-12);
  EXPECT_NEAR(c.LatencyS(), 0.01, 1e-12);
}

TEST(MockDisplay, RejectsImpossibleOptionsAndImages) {
  MockDisplayOptions o = Small();
  o.fill_factor = 0;
  EXPECT_THROW(MockDisplay{o}, InputError);
  o = Small();
  o.black_luminance_cd_m2 = 500;
  EXPECT_THROW(MockDisplay{o}, InputError);
  o = Small();
  o.oversampling = 0;
  EXPECT_THROW(MockDisplay{o}, InputError);
  MockDisplay d(Small());
  EXPECT_THROW(d.Show(cv::Mat(49, 10, CV_8UC1), 0), InputError);
  EXPECT_THROW(d.Show(cv::Mat(4, 4, CV_8UC3), 0), InputError);
  PresentationOptions p;
  p.markers.enabled = true;
  p.markers.cell_px = 10;
  EXPECT_THROW(d.SetPresentation(p), InputError);
}

}  // namespace
}  // namespace celestim
