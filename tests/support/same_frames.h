// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Two renders of one scene by two paths that must agree bit for bit (tile skipping, packets):
// the same radiance, label maps, L1 record and hit pixels.

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "render/renderer.h"

namespace celestim::testing {

inline void ExpectIdenticalFrames(const RenderedFrame& expected, const RenderedFrame& got) {
  EXPECT_EQ(got.stats.hit_pixels, expected.stats.hit_pixels);
  EXPECT_EQ(cv::norm(expected.radiance, got.radiance, cv::NORM_INF), 0.0);
  ASSERT_EQ(expected.labels.size(), got.labels.size());
  for (const auto& [name, map] : expected.labels) {
    EXPECT_EQ(cv::norm(map, got.labels.at(name), cv::NORM_INF), 0.0) << name;
  }
  EXPECT_EQ(expected.l1.dump(), got.l1.dump());
}

}  // namespace celestim::testing
