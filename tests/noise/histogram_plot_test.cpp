// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/histogram_plot.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

namespace celestim {
namespace {

TEST(IntensityHistogram, OneBinPerEightBitCode) {
  cv::Mat ramp(4, 256, CV_8UC1);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 256; ++c) ramp.at<uint8_t>(r, c) = static_cast<uint8_t>(c);
  }
  const std::vector<double> h = IntensityHistogram(ramp, 255, 256);
  ASSERT_EQ(h.size(), 256u);
  for (const double count : h) EXPECT_EQ(count, 4);
}

TEST(IntensityHistogram, SixteenBitAndOutOfRange) {
  cv::Mat image = (cv::Mat_<float>(1, 5) << -0.5f, 0.0f, 0.49f, 0.5f, 2.0f);
  const std::vector<double> h = IntensityHistogram(image, 1.0, 2);
  EXPECT_EQ(h[0], 3);  // −0.5 falls in the first bin
  EXPECT_EQ(h[1], 2);  // 2.0 falls in the last
  cv::Mat wide(1, 3, CV_16UC1);
  wide.at<uint16_t>(0) = 0;
  wide.at<uint16_t>(1) = 32767;
  wide.at<uint16_t>(2) = 65535;
  EXPECT_EQ(IntensityHistogram(wide, 65535, 4), (std::vector<double>{1, 1, 0, 1}));
}

bool HasColourIn(const cv::Mat& plot, const cv::Rect& region, const cv::Vec3b& colour) {
  const cv::Mat part = plot(region);
  for (int r = 0; r < part.rows; ++r) {
    for (int c = 0; c < part.cols; ++c) {
      const cv::Vec3b p = part.at<cv::Vec3b>(r, c);
      if (cv::norm(cv::Vec3d(p[0], p[1], p[2]) - cv::Vec3d(colour[0], colour[1], colour[2])) < 30)
        return true;
    }
  }
  return false;
}

TEST(PlotHistograms, BeforeAndAfterWhereTheirPixelsAre) {
  const cv::Mat before(64, 64, CV_8UC1, cv::Scalar(0));      // all in the first bin
  const cv::Mat after(64, 64, CV_16UC1, cv::Scalar(65535));  // all in the last bin
  const cv::Mat plot = PlotHistograms(before, 255, after, 65535);
  ASSERT_EQ(plot.type(), CV_8UC3);
  ASSERT_EQ(plot.size(), cv::Size(900, 500));
  // Plot area: x 80 … 875, y 50 … 440. Peaks reach the top edge at their end of the axis.
  const cv::Vec3b blue(180, 90, 20);
  const cv::Vec3b red(30, 30, 215);
  EXPECT_TRUE(HasColourIn(plot, cv::Rect(78, 46, 8, 8), blue));
  EXPECT_TRUE(HasColourIn(plot, cv::Rect(868, 46, 8, 8), red));
  EXPECT_FALSE(HasColourIn(plot, cv::Rect(400, 46, 60, 20), red));
  // The bodies of the axis: red is low at the left, blue low at the right.
  EXPECT_TRUE(HasColourIn(plot, cv::Rect(300, 436, 20, 6), red));
}

TEST(PlotHistograms, WritesPng) {
  const auto path = std::filesystem::temp_directory_path() / "celestim_histogram_test.png";
  cv::Mat image(32, 32, CV_8UC1);
  cv::randu(image, 0, 255);
  WriteHistogramPlot(path.string(), PlotHistograms(image, 255, image, 255, {.log_counts = true}));
  const cv::Mat back = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(back.type(), CV_8UC3);
  EXPECT_EQ(back.cols, 900);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace celestim
