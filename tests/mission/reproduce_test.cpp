// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The reproduction's template sweep renders a generated body with its boulders and craters.

#include "mission/reproduce.h"

#include <gtest/gtest.h>

#include "tests/support/generated_body.h"

namespace celestim {
namespace {

TEST(ReproduceSweep, GeneratedBodyTemplatesKeepTheirBoulders) {
  const RenderJob job = testing::GeneratedBodyJob(96, {});
  const double full_scale = job.scene.RadianceFullScale();
  const cv::Mat expected = cv::min(testing::DirectRadiance(job, true) / full_scale, 1.0);
  const cv::Mat bare = cv::min(testing::DirectRadiance(job, false) / full_scale, 1.0);
  ReproduceOptions options;
  options.models = {ReflectanceDesc{"lambert", {{"albedo", 1.0}}}};
  options.albedos = {0.2};
  options.num_intensities = 1;
  options.margin_fraction = 0.0;
  options.progress = false;
  options.num_threads = 2;
  // The real frame is the render with features, so the matched Sun is the nominal one.
  const SweepTemplates sweep = RenderSweep(job, expected, options);
  ASSERT_EQ(sweep.sources.size(), 1u);
  const cv::Mat got = sweep.sources[0].load();
  ASSERT_EQ(got.size(), expected.size());
  EXPECT_LT(cv::norm(got, expected, cv::NORM_INF), 1e-4);
  EXPECT_GT(testing::DifferingPixels(got, bare, 0.02), 50);
}

}  // namespace
}  // namespace celestim
