// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/image_io.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"

namespace celestim {
namespace {

std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("celestim_image_io_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(QuantizeRadiance, ScalesRoundsAndSaturates) {
  cv::Mat radiance = (cv::Mat_<float>(1, 5) << -1.0f, 0.0f, 0.5f, 1.0f, 3.0f);
  const cv::Mat dn16 = QuantizeRadiance(radiance, 2.0, 16);
  ASSERT_EQ(dn16.type(), CV_16UC1);
  EXPECT_EQ(dn16.at<uint16_t>(0), 0);
  EXPECT_EQ(dn16.at<uint16_t>(1), 0);
  EXPECT_EQ(dn16.at<uint16_t>(2), 16384);  // round(0.25 · 65535) = 16383.75 → 16384
  EXPECT_EQ(dn16.at<uint16_t>(3), 32768);  // round(32767.5) = 32768
  EXPECT_EQ(dn16.at<uint16_t>(4), 65535);
  const cv::Mat dn8 = QuantizeRadiance(radiance, 2.0, 8);
  EXPECT_EQ(dn8.at<uint8_t>(3), 128);
}

TEST(ImageIo, PngAndTiffRoundTrip) {
  const auto dir = TempDir("round_trip");
  cv::Mat image16(7, 9, CV_16UC1);
  cv::randu(image16, 0, 65535);
  WritePng((dir / "a.png").string(), image16);
  const cv::Mat back16 = ReadImage((dir / "a.png").string());
  ASSERT_EQ(back16.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(image16, back16, cv::NORM_INF), 0.0);

  cv::Mat radiance(5, 6, CV_32FC1);
  cv::randu(radiance, -1e3, 1e6);
  radiance.at<float>(0, 0) = 1.2345678e-30f;
  WriteFloatTiff((dir / "r.tiff").string(), radiance);
  const cv::Mat back = ReadImage((dir / "r.tiff").string());
  ASSERT_EQ(back.type(), CV_32FC1);
  EXPECT_EQ(cv::norm(radiance, back, cv::NORM_INF), 0.0);

  // Three-channel maps (normals, body_xyz) too: OpenCV's default for them is lossy LogLuv.
  cv::Mat normals(5, 6, CV_32FC3);
  cv::randu(normals, -1.0, 1.0);
  normals.at<cv::Vec3f>(1, 2) = cv::Vec3f(0.123456789f, -1e-20f, 3.0e7f);
  WriteFloatTiff((dir / "n.tiff").string(), normals);
  const cv::Mat normals_back = ReadImage((dir / "n.tiff").string());
  ASSERT_EQ(normals_back.type(), CV_32FC3);
  EXPECT_EQ(cv::norm(normals, normals_back, cv::NORM_INF), 0.0);
  // No temporary file left next to the outputs.
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 3u);
  std::filesystem::remove_all(dir);
}

TEST(ImageIo, WriteFailureLeavesNothing) {
  const auto dir = TempDir("failure");
  std::filesystem::create_directories(dir / "taken");
  // The target is a directory: the rename fails and the temporary file is removed.
  EXPECT_THROW(WriteTextAtomically((dir / "taken").string(), "x"), InputError);
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1u);
  std::filesystem::remove_all(dir);
}

// CRC-32 of PNG chunks (ISO 3309), bit by bit.
std::uint32_t Crc32(const unsigned char* data, std::size_t n) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

TEST(ImageIo, APngDeclaringHugeDimensionsIsInputError) {
  std::vector<unsigned char> png;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(1, 1, CV_8UC1, cv::Scalar(7)), png));
  // IHDR follows the 8-byte signature: length (4), "IHDR" (4), width (4), height (4), ...
  ASSERT_EQ(std::string(png.begin() + 12, png.begin() + 16), "IHDR");
  for (const std::size_t at : {std::size_t{16}, std::size_t{20}}) {  // 100 000 × 100 000 px
    png[at] = 0x00, png[at + 1] = 0x01, png[at + 2] = 0x86, png[at + 3] = 0xA0;
  }
  const std::uint32_t crc = Crc32(png.data() + 12, 17);  // type + 13 data bytes
  for (int i = 0; i < 4; ++i) png[29 + i] = static_cast<unsigned char>(crc >> (24 - 8 * i));
  const auto dir = TempDir("huge_png");
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "huge.png").string();
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  try {
    ReadImage(path);
    FAIL() << "decoded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(ImageIo, MissingImageIsInputError) {
  EXPECT_THROW(ReadImage("/nonexistent/celestim.png"), InputError);
}

}  // namespace
}  // namespace celestim
