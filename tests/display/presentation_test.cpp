// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "display/presentation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/errors.h"
#include "display/frame_marker.h"

namespace celestim {
namespace {

TEST(BayerThreshold, IsTheStandard8x8OrderedDitherMatrix) {
  const int row0[8] = {0, 32, 8, 40, 2, 34, 10, 42};
  const int row1[8] = {48, 16, 56, 24, 50, 18, 58, 26};
  std::set<std::uint32_t> seen;
  for (int x = 0; x < 8; ++x) {
    EXPECT_EQ(BayerThreshold(x, 0), static_cast<std::uint32_t>(row0[x]));
    EXPECT_EQ(BayerThreshold(x, 1), static_cast<std::uint32_t>(row1[x]));
    for (int y = 0; y < 8; ++y) {
      seen.insert(BayerThreshold(x, y));
      EXPECT_EQ(BayerThreshold(x, y), BayerThreshold(x + 8, y + 16));  // period 8
    }
  }
  EXPECT_EQ(seen.size(), 64u);
}

TEST(DriveCodeTable, IdentityQuantisationIsRoundHalfUp) {
  const DriveCodeTable t8 = DriveCodeTable::Build(8, 8, {}, false);
  for (std::uint32_t v = 0; v < 256; ++v) EXPECT_EQ(t8.Code(v, 0, 0), v);
  const DriveCodeTable t16_10 = DriveCodeTable::Build(16, 10, {}, false);
  const DriveCodeTable t16_8 = DriveCodeTable::Build(16, 8, {}, false);
  for (std::uint32_t v = 0; v < 65536; ++v) {
    ASSERT_EQ(t16_10.Code(v, 0, 0),
              static_cast<std::uint32_t>(std::floor(v * 1023.0 / 65535.0 + 0.5)));
    ASSERT_EQ(t16_8.Code(v, 0, 0), static_cast<std::uint32_t>(std::floor(v / 257.0 + 0.5)));
  }
  // 8-bit input on a 10-bit screen: 255 → 1023, 128 → round(513.6) = 514.
  const DriveCodeTable t8_10 = DriveCodeTable::Build(8, 10, {}, false);
  EXPECT_EQ(t8_10.Code(255, 0, 0), 1023u);
  EXPECT_EQ(t8_10.Code(128, 0, 0), 514u);
}

TEST(DriveCodeTable, DitheringKeepsTheMeanOfEvery8x8Block) {
  const DriveCodeTable table = DriveCodeTable::Build(16, 8, {}, true);
  for (std::uint32_t v : {0u, 1u, 128u, 257u, 300u, 32767u, 40000u, 65534u, 65535u}) {
    const double exact = v * 255.0 / 65535.0;
    double sum = 0;
    for (int y = 0; y < 8; ++y) {
      for (int x = 0; x < 8; ++x) {
        const std::uint32_t c = table.Code(v, x + 16, y + 8);
        EXPECT_TRUE(c == static_cast<std::uint32_t>(std::floor(exact)) ||
                    c == static_cast<std::uint32_t>(std::ceil(exact)))
            << v;
        sum += c;
      }
    }
    // The mean is the level quantised to 1/64 of a code.
    EXPECT_NEAR(sum / 64.0, exact, 0.5 / 64.0 + 1e-12) << v;
    EXPECT_DOUBLE_EQ(sum, static_cast<double>(table.entries[v]));
  }
}

TEST(DriveCodeTable, LutEntriesAreLookedUpExactlyAndInterpolatedBetween) {
  IntensityLut lut;
  for (int k = 0; k < 256; ++k)
    lut.levels.push_back(std::round(255 * std::pow(k / 255.0, 1 / 2.2)) / 255);
  const DriveCodeTable table = DriveCodeTable::Build(8, 8, lut, false);
  for (int k = 0; k < 256; ++k) {
    EXPECT_EQ(table.Code(k, 0, 0), static_cast<std::uint32_t>(std::round(255 * lut.levels[k])));
  }
  // Two entries: a linear ramp from 0.2 to 0.6 of full scale.
  IntensityLut two{{0.2, 0.6}};
  const DriveCodeTable t = DriveCodeTable::Build(16, 10, two, false);
  EXPECT_EQ(t.Code(0, 0, 0), static_cast<std::uint32_t>(std::floor(0.2 * 1023 + 0.5)));
  EXPECT_EQ(t.Code(65535, 0, 0), static_cast<std::uint32_t>(std::floor(0.6 * 1023 + 0.5)));
  EXPECT_EQ(t.Code(32768, 0, 0),
            static_cast<std::uint32_t>(std::floor((0.2 + 0.4 * 32768 / 65535.0) * 1023 + 0.5)));
  EXPECT_DOUBLE_EQ(two.Evaluate(0.5), 0.4);
}

TEST(IntensityLut, RejectsBadEntries) {
  EXPECT_THROW((IntensityLut{{0.5}}).Check(), InputError);
  EXPECT_THROW((IntensityLut{{0.0, 1.5}}).Check(), InputError);
  EXPECT_THROW((IntensityLut{{0.0, NAN}}).Check(), InputError);
  try {
    IntensityLut{{0.0, 0.5, -0.1}}.Check();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("entry 2"), std::string::npos) << e.what();
  }
}

TEST(ImageOrigin, CentresOnWholePixelsOrUsesTheOffset) {
  PresentationOptions centred;
  EXPECT_EQ(ImageOrigin({1001, 777}, {2560, 1440}, centred), cv::Point(779, 331));
  EXPECT_EQ(ImageOrigin({2560, 1440}, {2560, 1440}, centred), cv::Point(0, 0));
  PresentationOptions offset;
  offset.centered = false;
  offset.offset_x_px = 3;
  offset.offset_y_px = 5;
  EXPECT_EQ(ImageOrigin({1001, 777}, {2560, 1440}, offset), cv::Point(3, 5));
  try {
    ImageOrigin({2560, 1440}, {2560, 1440}, offset);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit on the 2560x1440 screen"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ImageOrigin({2561, 10}, {2560, 1440}, centred), InputError);
}

TEST(CheckDisplayImage, AcceptsOnlyGreyIntegerImages) {
  EXPECT_NO_THROW(CheckDisplayImage(cv::Mat(3, 3, CV_8UC1)));
  EXPECT_NO_THROW(CheckDisplayImage(cv::Mat(3, 3, CV_16UC1)));
  EXPECT_THROW(CheckDisplayImage(cv::Mat(3, 3, CV_8UC3)), InputError);
  EXPECT_THROW(CheckDisplayImage(cv::Mat(3, 3, CV_32FC1)), InputError);
  EXPECT_THROW(CheckDisplayImage(cv::Mat()), InputError);
}

TEST(ComposeScreenCodes, PlacesTheImageOverTheBackgroundAndDrawsTheMarker) {
  cv::Mat image(3, 5, CV_8UC1);
  cv::randu(image, 0, 256);
  PresentationOptions options;
  options.centered = false;
  options.offset_x_px = 7;
  options.offset_y_px = 2;
  options.background_level = 0.5;
  const cv::Mat screen = ComposeScreenCodes(image, 0, {40, 30}, 8, options);
  ASSERT_EQ(screen.type(), CV_16UC1);
  EXPECT_EQ(screen.at<std::uint16_t>(0, 0), 128);  // floor(127.5 + 0.5)
  cv::Mat placed;
  screen(cv::Rect(7, 2, 5, 3)).convertTo(placed, CV_8U);
  EXPECT_EQ(cv::countNonZero(placed != image), 0);
  EXPECT_EQ(cv::countNonZero(screen != 128), 15 - cv::countNonZero(image == 128));

  options.markers.enabled = true;
  options.markers.cell_px = 1;
  options.markers.corner = Corner::kBottomRight;
  const cv::Mat marked = ComposeScreenCodes(image, 12345, {40, 30}, 8, options);
  const cv::Rect patch = MarkerRect({40, 30}, options.markers);
  EXPECT_EQ(patch, cv::Rect(26, 20, 14, 10));
  const MarkerDecodeResult r = DecodeFrameMarker(marked, cv::Rect2d(patch));
  ASSERT_TRUE(r.ok()) << r.Describe();
  EXPECT_EQ(r.frame_id, 12345u);
}

}  // namespace
}  // namespace celestim
