// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "display/frame_marker.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "core/errors.h"

namespace celestim {
namespace {

cv::Mat DrawOnScreen(std::uint32_t id, int cell, const cv::Size& screen_size, cv::Rect* patch) {
  cv::Mat screen(screen_size, CV_16UC1, cv::Scalar(0));
  cv::randu(screen, 0, 1024);  // image content around the patch
  FrameMarkerOptions options;
  options.enabled = true;
  options.cell_px = cell;
  options.corner = Corner::kTopRight;
  options.margin_px = 3;
  *patch = MarkerRect(screen_size, options);
  DrawFrameMarker(screen, *patch, id, 1023);
  return screen;
}

TEST(FrameMarker, RoundTripsConsecutiveAndRandomIdsOnScreenPixels) {
  std::mt19937 rng(7);
  for (int cell : {1, 2, 5}) {
    for (std::uint32_t i = 0; i < 1000; ++i) {
      const std::uint32_t id = cell == 5 ? static_cast<std::uint32_t>(rng()) : 4294966000u + i;
      cv::Rect patch;
      const cv::Mat screen = DrawOnScreen(id, cell, {200, 120}, &patch);
      const MarkerDecodeResult r = DecodeFrameMarker(screen, cv::Rect2d(patch));
      ASSERT_TRUE(r.ok()) << "cell " << cell << " id " << id << ": " << r.Describe();
      ASSERT_EQ(r.frame_id, id);
      // Samples spread over ±1/4 cell mix in neighbours only when a cell is one pixel.
      if (cell > 1) {
        ASSERT_DOUBLE_EQ(r.min_bit_contrast, 1.0);
      }
      ASSERT_GT(r.min_bit_contrast, 0.5);
    }
  }
}

TEST(FrameMarker, PlacesThePatchInTheConfiguredCorner) {
  FrameMarkerOptions o;
  o.cell_px = 4;
  o.margin_px = 2;
  const cv::Size screen(2560, 1440);
  o.corner = Corner::kTopLeft;
  EXPECT_EQ(MarkerRect(screen, o), cv::Rect(2, 2, 56, 40));
  o.corner = Corner::kTopRight;
  EXPECT_EQ(MarkerRect(screen, o), cv::Rect(2560 - 2 - 56, 2, 56, 40));
  o.corner = Corner::kBottomLeft;
  EXPECT_EQ(MarkerRect(screen, o), cv::Rect(2, 1440 - 2 - 40, 56, 40));
  o.corner = Corner::kBottomRight;
  EXPECT_EQ(MarkerRect(screen, o), cv::Rect(2502, 1398, 56, 40));
  EXPECT_THROW(MarkerRect({50, 50}, o), InputError);
}

// What a camera behind the collimator sees: 1.45 screen pixels per camera pixel, a slight
// rotation, blur, gain, black level and noise. Decoded through the screen → camera mapping.
TEST(FrameMarker, DecodesThroughASimulatedCameraView) {
  const int cell = 6;
  const double scale = 1.0 / 1.45, angle = 0.02;  // rad
  const cv::Point2d offset(17.3, 11.6);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 4.0f);
  for (std::uint32_t id = 5000; id < 5200; ++id) {
    cv::Mat screen(80, 120, CV_32FC1, cv::Scalar(0));
    const cv::Rect patch(10, 10, kMarkerCols * cell, kMarkerRows * cell);
    DrawFrameMarker(screen, patch, id, 1.0);
    // Camera pixel = A · screen point + t (pixel-centre convention of both images).
    const double c = std::cos(angle) * scale, s = std::sin(angle) * scale;
    const cv::Matx23d a(c, -s, offset.x, s, c, offset.y);
    cv::Mat warp(2, 3, CV_64FC1);
    // warpAffine maps pixel indices: with centres at +0.5, x_idx' = A x_idx + A·(0.5,0.5) − 0.5.
    for (int r = 0; r < 2; ++r) {
      warp.at<double>(r, 0) = a(r, 0);
      warp.at<double>(r, 1) = a(r, 1);
      warp.at<double>(r, 2) = a(r, 2) + 0.5 * (a(r, 0) + a(r, 1)) - 0.5;
    }
    cv::Mat camera;
    cv::Mat blurred;
    cv::GaussianBlur(screen, blurred, cv::Size(0, 0), 0.6);
    cv::warpAffine(blurred, camera, warp, cv::Size(100, 70), cv::INTER_AREA);
    camera = camera * 900.0 + 60.0;  // gain and black level, in camera DN
    for (auto it = camera.begin<float>(); it != camera.end<float>(); ++it) *it += noise(rng);
    cv::Mat dn;
    camera.convertTo(dn, CV_16U);
    const MarkerDecodeResult r = DecodeFrameMarker(dn, [&](cv::Point2d m) {
      const cv::Point2d p(patch.x + m.x * cell, patch.y + m.y * cell);
      return cv::Point2d(a(0, 0) * p.x + a(0, 1) * p.y + a(0, 2),
                         a(1, 0) * p.x + a(1, 1) * p.y + a(1, 2));
    });
    ASSERT_TRUE(r.ok()) << id << ": " << r.Describe();
    ASSERT_EQ(r.frame_id, id);
    EXPECT_NEAR(r.black_level, 60.0, 40.0);
    EXPECT_NEAR(r.white_level, 960.0, 120.0);
  }
}

TEST(FrameMarker, AnExposureStraddlingTwoFramesIsNotMisread) {
  for (std::uint32_t id = 0; id < 300; ++id) {
    cv::Mat a(10, 14, CV_32FC1), b(10, 14, CV_32FC1);
    DrawFrameMarker(a, cv::Rect(0, 0, 14, 10), id, 1.0);
    DrawFrameMarker(b, cv::Rect(0, 0, 14, 10), id + 1, 1.0);
    for (double w : {0.5, 0.4, 0.3}) {
      const cv::Mat mixed = (1 - w) * a + w * b;
      const MarkerDecodeResult r = DecodeFrameMarker(mixed, cv::Rect2d(0, 0, 14, 10));
      // Either the frame that dominated the exposure, or an explicit refusal: never another id.
      if (r.ok()) {
        EXPECT_TRUE(w < 0.5 && r.frame_id == id) << id << " " << w << " read " << r.frame_id;
      } else {
        EXPECT_EQ(r.status, MarkerStatus::kAmbiguousBit);
      }
    }
  }
}

TEST(FrameMarker, DetectsMisreadsAndMissingMarkers) {
  cv::Mat m(10, 14, CV_8UC1);
  DrawFrameMarker(m, cv::Rect(0, 0, 14, 10), 777, 255);
  // Swap one bit pair (cells (1,1) and (2,1)): every bit is clear but the CRC fails.
  std::swap(m.at<std::uint8_t>(1, 1), m.at<std::uint8_t>(1, 2));
  EXPECT_EQ(DecodeFrameMarker(m, cv::Rect2d(0, 0, 14, 10)).status, MarkerStatus::kChecksumMismatch);
  const cv::Mat flat(10, 14, CV_8UC1, cv::Scalar(100));
  EXPECT_EQ(DecodeFrameMarker(flat, cv::Rect2d(0, 0, 14, 10)).status, MarkerStatus::kNoMarker);
  cv::Mat noise(10, 14, CV_8UC1);
  cv::randu(noise, 0, 256);
  EXPECT_FALSE(DecodeFrameMarker(noise, cv::Rect2d(0, 0, 14, 10)).ok());
  EXPECT_THROW(DecodeFrameMarker(cv::Mat(10, 14, CV_8UC3), cv::Rect2d(0, 0, 14, 10)), InputError);
}

}  // namespace
}  // namespace celestim
