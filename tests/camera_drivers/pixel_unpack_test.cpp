// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

#include "camera_drivers/pixel_unpack.h"

#include <gtest/gtest.h>

#include <array>
#include <opencv2/core.hpp>

namespace celestim {
namespace {

// Byte layouts worked out by hand from the GigE Vision packed formats (camera_drivers/
// pixel_unpack.h): p0 = 0xABC, p1 = 0x123 in Mono12Packed; p0 = 0x2F5, p1 = 0x10A in Mono10Packed.
TEST(UnpackPixels, Mono12PackedByHand) {
  const std::array<std::uint8_t, 3> bytes{0xAB, 0x3C, 0x12};
  cv::Mat image;
  EXPECT_EQ(UnpackPixels(PixelFormat::kMono12Packed, bytes.data(), bytes.size(), 2, 1, image), 3u);
  ASSERT_EQ(image.type(), CV_16UC1);
  EXPECT_EQ(image.at<std::uint16_t>(0, 0), 0xABC);
  EXPECT_EQ(image.at<std::uint16_t>(0, 1), 0x123);
}

TEST(UnpackPixels, Mono10PackedByHand) {
  const std::array<std::uint8_t, 3> bytes{0xBD, 0x21, 0x42};
  cv::Mat image;
  UnpackPixels(PixelFormat::kMono10Packed, bytes.data(), bytes.size(), 2, 1, image);
  EXPECT_EQ(image.at<std::uint16_t>(0, 0), 0x2F5);
  EXPECT_EQ(image.at<std::uint16_t>(0, 1), 0x10A);
}

TEST(UnpackPixels, PackRoundTripsEveryFormatWithAnOddPixelCount) {
  const PixelFormat formats[] = {PixelFormat::kMono8,
                                 PixelFormat::kMono10,
                                 PixelFormat::kMono10Packed,
                                 PixelFormat::kMono12,
                                 PixelFormat::kMono12Packed,
                                 PixelFormat::kMono16};
  cv::RNG rng(7);
  for (PixelFormat format : formats) {
    const int bits = PixelFormatBits(format);
    cv::Mat image(7, 5, bits == 8 ? CV_8UC1 : CV_16UC1);
    rng.fill(image, cv::RNG::UNIFORM, 0, 1 << bits);
    std::vector<std::uint8_t> bytes(PayloadBytes(format, 5, 7));
    PackPixels(format, image, bytes.data());
    cv::Mat back;
    UnpackPixels(format, bytes.data(), bytes.size(), 5, 7, back);
    EXPECT_EQ(cv::norm(image, back, cv::NORM_INF), 0) << PixelFormatName(format);
  }
  EXPECT_EQ(PayloadBytes(PixelFormat::kMono12Packed, 5, 7), 53u);  // ceil(35 * 1.5)
}

TEST(UnpackPixels, ShortPayloadLeavesTheRestZero) {
  const std::array<std::uint8_t, 3> bytes{1, 2, 3};
  cv::Mat image;
  EXPECT_EQ(UnpackPixels(PixelFormat::kMono8, bytes.data(), bytes.size(), 4, 2, image), 3u);
  EXPECT_EQ(image.at<std::uint8_t>(0, 2), 3);
  EXPECT_EQ(cv::countNonZero(image), 3);
}

}  // namespace
}  // namespace celestim
