// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// L2 maps through the pipeline: class maps keep their classes, float maps are never blended with
// the background, longitudes do not average across ±π, normals stay unit vectors.

#include "postproc/labels.h"

#include <gtest/gtest.h>

#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "core/errors.h"

namespace celestim {
namespace {

constexpr double kPi = std::numbers::pi;

PostprocTransform Window(int size, PixelBox box, int gamma, int alpha_u, int alpha_v, int m) {
  PostprocTransform t;
  t.source_width_px = t.source_height_px = size;
  t.box = box;
  t.gamma_u_px = t.gamma_v_px = gamma;
  t.alpha_u_px = alpha_u;
  t.alpha_v_px = alpha_v;
  t.output_width_px = t.output_height_px = m;
  t.Check();
  return t;
}

cv::Mat DiscMask(int size, cv::Point centre, int radius) {
  cv::Mat mask(size, size, CV_8UC1, cv::Scalar(0));
  cv::circle(mask, centre, radius, cv::Scalar(255), cv::FILLED);
  return mask;
}

std::set<int> Values16(const cv::Mat& map) {
  std::set<int> values;
  for (int r = 0; r < map.rows; ++r) {
    for (int c = 0; c < map.cols; ++c) values.insert(map.at<uint16_t>(r, c));
  }
  return values;
}

TEST(LabelMaps, ClassMapsAreResampledNearestAndKeepTheirValues) {
  const PostprocTransform t = Window(300, {100, 100, 80, 80}, 150, 30, 40, 64);
  cv::Mat instance(300, 300, CV_16UC1, cv::Scalar(0));
  cv::circle(instance, {140, 140}, 40, cv::Scalar(7), cv::FILLED);
  cv::circle(instance, {150, 150}, 10, cv::Scalar(3), cv::FILLED);
  const MapPolicy policy = MapPolicyFor("instance", instance, Interpolation::kArea);
  EXPECT_EQ(policy.interpolation, Interpolation::kNearest);
  PipelineWorkspace ws;
  cv::Mat s2;
  TransformLabelMap(instance, cv::Mat(), t, policy, ws, s2);
  EXPECT_EQ(s2.type(), CV_16UC1);
  EXPECT_EQ(Values16(s2), (std::set<int>{0, 3, 7}));
  // Each S2 pixel holds the S0 pixel under its centre.
  for (int r = 0; r < 64; r += 7) {
    for (int c = 0; c < 64; c += 5) {
      const Eigen::Vector2d p0 = t.S2ToS0({c + 0.5, r + 0.5});
      EXPECT_EQ(s2.at<uint16_t>(r, c),
                instance.at<uint16_t>(static_cast<int>(p0.y()), static_cast<int>(p0.x())));
    }
  }
}

TEST(LabelMaps, DepthIsAveragedOverBodyPixelsOnly) {
  const PostprocTransform t = Window(300, {100, 100, 81, 81}, 160, 40, 40, 32);
  const cv::Mat mask = DiscMask(300, {140, 140}, 40);
  cv::Mat depth(300, 300, CV_32FC1, cv::Scalar(0));
  depth.setTo(1000.0f, mask);
  std::map<std::string, cv::Mat> maps = {{"mask_silhouette/ball", mask}, {"depth_range", depth}};
  const cv::Mat coverage = BodyCoverage(maps);
  ASSERT_FALSE(coverage.empty());
  EXPECT_EQ(cv::countNonZero(coverage != mask), 0);
  PipelineWorkspace ws;
  for (Interpolation i : {Interpolation::kArea, Interpolation::kBilinear}) {
    const MapPolicy policy = MapPolicyFor("depth_range", depth, i);
    EXPECT_TRUE(policy.body_pixels_only);
    for (const cv::Mat& cov : {coverage, cv::Mat()}) {  // from the masks, or the map's nonzeros
      cv::Mat s2;
      TransformLabelMap(depth, cov, t, policy, ws, s2);
      int body = 0;
      for (int r = 0; r < 32; ++r) {
        for (int c = 0; c < 32; ++c) {
          const float v = s2.at<float>(r, c);
          EXPECT_TRUE(v == 0.0f || std::abs(v - 1000.0f) < 1e-3f) << v;
          body += v != 0.0f;
        }
      }
      EXPECT_GT(body, 200);
    }
  }
  // Without the body-only rule the limb would blend with the background's 0.
  cv::Mat plain;
  TransformLabelMap(
      depth, coverage, t, {Interpolation::kArea, false, ValueKind::kScalar}, ws, plain);
  cv::Mat limb = (plain > 1.0f) & (plain < 999.0f);
  EXPECT_GT(cv::countNonZero(limb), 10);
}

TEST(LabelMaps, LongitudeUsesACircularMeanAcrossTheAntimeridian) {
  const PostprocTransform t = Window(64, {0, 0, 64, 64}, 64, 0, 0, 16);
  cv::Mat longitude(64, 64, CV_32FC1);
  for (int r = 0; r < 64; ++r) {
    for (int c = 0; c < 64; ++c) {
      longitude.at<float>(r, c) = static_cast<float>((c % 2 ? 1 : -1) * (kPi - 0.01));
    }
  }
  const MapPolicy policy = MapPolicyFor("longitude", longitude, Interpolation::kArea);
  EXPECT_EQ(policy.kind, ValueKind::kAngle);
  PipelineWorkspace ws;
  cv::Mat s2;
  TransformLabelMap(longitude, cv::Mat(), t, policy, ws, s2);
  for (int r = 0; r < 16; ++r) {
    for (int c = 0; c < 16; ++c) EXPECT_GT(std::abs(s2.at<float>(r, c)), kPi - 1e-3);
  }
  EXPECT_EQ(DescribeMapPolicy(policy), "area over body pixels, circular mean");
}

TEST(LabelMaps, NormalsStayUnitVectors) {
  std::mt19937_64 rng(2);
  std::normal_distribution<float> normal(0, 1);
  const PostprocTransform t = Window(100, {20, 20, 50, 50}, 60, 5, 5, 16);
  const cv::Mat mask = DiscMask(100, {45, 45}, 25);
  cv::Mat normals(100, 100, CV_32FC3, cv::Scalar::all(0));
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) {
      if (!mask.at<uint8_t>(r, c)) continue;
      Eigen::Vector3f n(normal(rng), normal(rng), -std::abs(normal(rng)) - 0.5f);
      n.normalize();
      normals.at<cv::Vec3f>(r, c) = {n.x(), n.y(), n.z()};
    }
  }
  const MapPolicy policy = MapPolicyFor("normal_camera", normals, Interpolation::kArea);
  EXPECT_EQ(policy.kind, ValueKind::kUnitVector);
  PipelineWorkspace ws;
  cv::Mat s2;
  TransformLabelMap(normals, mask, t, policy, ws, s2);
  ASSERT_EQ(s2.type(), CV_32FC3);
  int body = 0;
  for (int r = 0; r < 16; ++r) {
    for (int c = 0; c < 16; ++c) {
      const cv::Vec3f n = s2.at<cv::Vec3f>(r, c);
      const float norm = std::sqrt(n.dot(n));
      EXPECT_TRUE(norm == 0.0f || std::abs(norm - 1.0f) < 1e-5f) << norm;
      body += norm > 0;
    }
  }
  EXPECT_GT(body, 100);
}

TEST(LabelMaps, MapOfTheWrongSizeIsAnInputError) {
  const PostprocTransform t = Window(100, {20, 20, 50, 50}, 60, 5, 5, 16);
  PipelineWorkspace ws;
  cv::Mat s2;
  const cv::Mat small(50, 50, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(TransformLabelMap(
                   small, cv::Mat(), t, MapPolicyFor("x", small, Interpolation::kArea), ws, s2),
               InputError);
}

}  // namespace
}  // namespace celestim
