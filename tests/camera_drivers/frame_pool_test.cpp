// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "camera_drivers/frame_pool.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace celestim {
namespace {

TEST(FramePool, AReleasedImageIsReusedAndAHeldOneNever) {
  FramePool pool(3);
  cv::Mat first = pool.Acquire({64, 32}, CV_16UC1);
  const uchar* first_data = first.data;
  first.release();  // the caller let go
  cv::Mat second = pool.Acquire({64, 32}, CV_16UC1);
  EXPECT_EQ(second.data, first_data);
  EXPECT_EQ(pool.allocations(), 1u);
  // Held: each new frame gets memory of its own.
  cv::Mat third = pool.Acquire({64, 32}, CV_16UC1);
  cv::Mat view = third(cv::Rect(0, 0, 8, 8));  // a view holds it too
  third.release();
  cv::Mat fourth = pool.Acquire({64, 32}, CV_16UC1);
  EXPECT_NE(fourth.data, second.data);
  EXPECT_NE(fourth.data, view.datastart);
  EXPECT_EQ(pool.allocations(), 3u);
}

TEST(FramePool, KeepsAtMostItsCapacityAndReplacesFreeImagesOfAnotherShape) {
  FramePool pool(2);
  std::vector<cv::Mat> held;
  for (int i = 0; i < 5; ++i) held.push_back(pool.Acquire({16, 16}, CV_8UC1));
  EXPECT_EQ(pool.size(), 2u);
  EXPECT_EQ(pool.allocations(), 5u);
  held.clear();
  // A new shape (ROI or format change) takes the place of a free image of the old one.
  const cv::Mat wide = pool.Acquire({32, 16}, CV_16UC1);
  EXPECT_EQ(pool.size(), 2u);
  const uchar* wide_data = wide.data;
  cv::Mat again;
  {
    cv::Mat copy = wide;  // still held through `wide`
  }
  again = pool.Acquire({32, 16}, CV_16UC1);
  EXPECT_NE(again.data, wide_data);
  EXPECT_EQ(again.size(), cv::Size(32, 16));
  EXPECT_EQ(again.type(), CV_16UC1);
}

TEST(FramePool, ZeroCapacityAllocatesEveryTime) {
  FramePool pool(0);
  for (int i = 0; i < 4; ++i) pool.Acquire({8, 8}, CV_8UC1);
  EXPECT_EQ(pool.allocations(), 4u);
  EXPECT_EQ(pool.size(), 0u);
}

// A consumer thread that keeps every other frame for a while: no frame it holds is written over.
TEST(FramePool, FramesHeldByAnotherThreadKeepTheirContents) {
  FramePool pool(4);
  std::vector<cv::Mat> kept;
  std::vector<int> kept_values;
  for (int frame = 0; frame < 200; ++frame) {
    cv::Mat image = pool.Acquire({32, 32}, CV_16UC1);
    image.setTo(frame);
    if (frame % 2 == 0) {
      kept.push_back(image);
      kept_values.push_back(frame);
    }
    if (kept.size() > 3) {
      std::thread consumer([taken = std::move(kept.front())]() mutable { taken.release(); });
      consumer.join();
      kept.erase(kept.begin());
      kept_values.erase(kept_values.begin());
    }
    for (std::size_t i = 0; i < kept.size(); ++i) {
      ASSERT_EQ(kept[i].at<std::uint16_t>(5, 7), kept_values[i]) << "frame " << frame;
    }
  }
  EXPECT_LE(pool.allocations(), 12u);  // reuse happened
}

}  // namespace
}  // namespace celestim
