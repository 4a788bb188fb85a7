// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Binarisation, Otsu's threshold and blob grouping on images whose answer is known by
// construction.

#include "postproc/blobs.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <tuple>

#include "core/errors.h"

namespace celestim {
namespace {

BlobGroup Find(const cv::Mat& image, double threshold, const BlobOptions& options = {}) {
  BlobWorkspace ws;
  return FindBlobs(image, threshold, 0.0, options, ws);
}

double Otsu(const cv::Mat& image) {
  IntensityHistogram h;
  h.Build(image);
  return h.OtsuThreshold();
}

TEST(Otsu, TwoLevelImageSplitsHalfWayAndConstantImageHasNoForeground) {
  cv::Mat image(40, 50, CV_8UC1, cv::Scalar(20));
  image(cv::Rect(10, 10, 5, 5)).setTo(220);
  EXPECT_EQ(Otsu(image), 119.0);  // middle of the run 20 … 219 of equal maxima
  cv::Mat wide(40, 50, CV_16UC1, cv::Scalar(1000));
  wide(cv::Rect(0, 0, 25, 40)).setTo(3000);
  EXPECT_EQ(Otsu(wide), 1999.0);
  const cv::Mat constant(30, 30, CV_8UC1, cv::Scalar(77));
  EXPECT_EQ(Otsu(constant), 77.0);
  EXPECT_TRUE(Find(constant, Otsu(constant)).Empty());
}

// The same classes as OpenCV's Otsu: the two thresholds may differ only across empty bins (a run
// of equal maxima, where OpenCV takes the first and we take the middle).
TEST(Otsu, SplitsNoisyImagesLikeOpenCv) {
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 20; ++trial) {
    std::normal_distribution<double> dark(20 + trial, 6), bright(150 + 3 * trial, 30);
    cv::Mat image8(64, 80, CV_8UC1), image16(64, 80, CV_16UC1);
    for (int r = 0; r < 64; ++r) {
      for (int c = 0; c < 80; ++c) {
        const double v = std::clamp(c < 20 + trial ? bright(rng) : dark(rng), 0.0, 255.0);
        image8.at<uint8_t>(r, c) = cv::saturate_cast<uint8_t>(v);
        image16.at<uint16_t>(r, c) = cv::saturate_cast<uint16_t>(v * 200.0);
      }
    }
    for (const cv::Mat& image : {image8, image16}) {
      cv::Mat unused;
      const double ours = Otsu(image);
      const double theirs = cv::threshold(image, unused, 0, 65535, cv::THRESH_OTSU);
      EXPECT_GE(ours, theirs);
      EXPECT_EQ(cv::countNonZero((image > theirs) & (image <= ours)), 0)
          << "thresholds " << ours << " and " << theirs;
    }
  }
}

TEST(Otsu, SeparatesTwoNoisyPopulations) {
  std::mt19937_64 rng(1);
  std::normal_distribution<float> dark(0.1f, 0.02f), bright(0.8f, 0.05f);
  cv::Mat image(100, 100, CV_32FC1);
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) image.at<float>(r, c) = c < 70 ? dark(rng) : bright(rng);
  }
  const double t = Otsu(image);
  EXPECT_GT(t, 0.25);
  EXPECT_LT(t, 0.65);
  const BlobGroup group = Find(image, t);
  ASSERT_EQ(group.blobs.size(), 1u);
  EXPECT_EQ(group.box, (PixelBox{70, 0, 30, 100}));
}

TEST(Blobs, GroupsTheNLargestAndIgnoresSpecks) {
  cv::Mat image(100, 120, CV_8UC1, cv::Scalar(0));
  image(cv::Rect(10, 10, 20, 20)).setTo(200);  // 400 px
  image(cv::Rect(60, 50, 10, 30)).setTo(200);  // 300 px
  image(cv::Rect(100, 5, 3, 3)).setTo(200);    // 9 px
  image.at<uint8_t>(95, 115) = 200;            // 1 px
  BlobOptions options;
  options.num_blobs = 1;
  BlobGroup g = Find(image, 100, options);
  EXPECT_EQ(g.num_components, 4);
  EXPECT_EQ(g.box, (PixelBox{10, 10, 20, 20}));
  EXPECT_EQ(g.area_px, 400);
  options.num_blobs = 2;
  g = Find(image, 100, options);
  EXPECT_EQ(g.box, (PixelBox{10, 10, 60, 70}));  // union of both boxes
  EXPECT_EQ(g.area_px, 700);
  options.num_blobs = 10;
  options.min_blob_area_px = 5;
  g = Find(image, 100, options);
  EXPECT_EQ(g.num_components, 3);
  EXPECT_EQ(g.box, (PixelBox{10, 5, 93, 75}));
}

// The run-based labelling against OpenCV's connected components on random images.
TEST(Blobs, ComponentsMatchOpenCvOnRandomImages) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 40; ++trial) {
    const int width = 1 + static_cast<int>(rng() % 90), height = 1 + static_cast<int>(rng() % 70);
    cv::Mat noise(height, width, CV_8UC1);
    cv::randu(noise, 0, 256);
    cv::Mat image;
    cv::GaussianBlur(noise, image, {3, 3}, trial % 3 ? 1.0 : 0.01);
    const double threshold = 100 + trial % 60;
    for (int connectivity : {4, 8}) {
      BlobOptions options;
      options.connectivity = connectivity;
      options.num_blobs = 1000000;
      const BlobGroup g = Find(image, threshold, options);
      cv::Mat labels, stats, centroids;
      const int n = cv::connectedComponentsWithStats(
          image > threshold, labels, stats, centroids, connectivity, CV_32S);
      ASSERT_EQ(g.num_components, n - 1);
      std::multiset<std::tuple<int, int, int, int, int>> ours, theirs;
      for (const Blob& b : g.blobs) {
        ours.insert(
            {static_cast<int>(b.area_px), b.box.u_px, b.box.v_px, b.box.width_px, b.box.height_px});
      }
      for (int l = 1; l < n; ++l) {
        theirs.insert({stats.at<int>(l, cv::CC_STAT_AREA),
                       stats.at<int>(l, cv::CC_STAT_LEFT),
                       stats.at<int>(l, cv::CC_STAT_TOP),
                       stats.at<int>(l, cv::CC_STAT_WIDTH),
                       stats.at<int>(l, cv::CC_STAT_HEIGHT)});
      }
      EXPECT_EQ(ours, theirs) << "trial " << trial << ", connectivity " << connectivity;
    }
  }
}

TEST(Blobs, ConnectivityDecidesWhetherDiagonalPixelsJoin) {
  cv::Mat image(10, 10, CV_8UC1, cv::Scalar(0));
  image.at<uint8_t>(2, 2) = image.at<uint8_t>(3, 3) = image.at<uint8_t>(4, 4) = 255;
  BlobOptions options;
  options.connectivity = 8;
  EXPECT_EQ(Find(image, 0, options).num_components, 1);
  options.connectivity = 4;
  EXPECT_EQ(Find(image, 0, options).num_components, 3);
}

TEST(Blobs, CentreOfBrightnessWeightsAboveTheBackgroundAtPixelCentres) {
  cv::Mat image(20, 20, CV_16UC1, cv::Scalar(100));
  image.at<uint16_t>(5, 4) = 400;  // weight 300 at (4.5, 5.5)
  image.at<uint16_t>(5, 5) = 200;  // weight 100 at (5.5, 5.5)
  BlobWorkspace ws;
  const BlobGroup g = FindBlobs(image, 150, 100, {}, ws);
  ASSERT_FALSE(g.Empty());
  EXPECT_DOUBLE_EQ(g.cob_px.x(), (300 * 4.5 + 100 * 5.5) / 400);
  EXPECT_DOUBLE_EQ(g.cob_px.y(), 5.5);
  // A single bright pixel: its centre.
  cv::Mat one(9, 7, CV_8UC1, cv::Scalar(0));
  one.at<uint8_t>(3, 6) = 1;
  const BlobGroup single = Find(one, Otsu(one));
  EXPECT_EQ(single.box, (PixelBox{6, 3, 1, 1}));
  EXPECT_EQ(single.cob_px, Eigen::Vector2d(6.5, 3.5));
}

TEST(Blobs, MedianBackgroundIsTakenBelowTheThreshold) {
  cv::Mat image(10, 10, CV_8UC1, cv::Scalar(12));
  image.row(0).setTo(10);
  image(cv::Rect(0, 5, 10, 5)).setTo(250);
  IntensityHistogram h;
  h.Build(image);
  EXPECT_EQ(h.MedianAtOrBelow(100, -1), 12.0);
  EXPECT_EQ(h.MedianAtOrBelow(5, -1), -1.0);  // no pixel at or below 5
}

TEST(Blobs, RejectsUnusableImagesWithAClearError) {
  BlobWorkspace ws;
  EXPECT_THROW(FindBlobs(cv::Mat(), 0, 0, {}, ws), InputError);
  EXPECT_THROW(FindBlobs(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(1)), 0, 0, {}, ws), InputError);
  EXPECT_THROW(FindBlobs(cv::Mat(4, 4, CV_64FC1, cv::Scalar(1)), 0, 0, {}, ws), InputError);
  cv::Mat nan(4, 4, CV_32FC1, cv::Scalar(0));
  nan.at<float>(1, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(FindBlobs(nan, 0, 0, {}, ws), InputError);
  BlobOptions bad;
  bad.connectivity = 6;
  EXPECT_THROW(bad.Check(), InputError);
  bad = {};
  bad.num_blobs = 0;
  EXPECT_THROW(bad.Check(), InputError);
}

}  // namespace
}  // namespace celestim
