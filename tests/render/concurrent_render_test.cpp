// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Render is const and re-entrant: two threads rendering different cameras on one Renderer get,
// bit for bit, the images and labels each camera gives alone (each call traces in a frame context
// of its own). Also built with AddressSanitizer (celestim_render_asan_tests).

#include <gtest/gtest.h>

#include <thread>

#include "render/scene_builder.h"
#include "tests/support/generated_body.h"

namespace celestim {
namespace {

void ExpectSameFrame(const RenderedFrame& got, const RenderedFrame& expected, const char* what) {
  EXPECT_EQ(cv::norm(got.radiance, expected.radiance, cv::NORM_INF), 0.0) << what;
  ASSERT_EQ(got.labels.size(), expected.labels.size()) << what;
  for (const auto& [key, map] : expected.labels) {
    EXPECT_EQ(cv::norm(got.labels.at(key), map, cv::NORM_INF), 0.0) << what << " " << key;
  }
  EXPECT_EQ(got.l1, expected.l1) << what;
}

TEST(ConcurrentRender, TwoThreadsOnOneRendererGiveTheImagesEachGivesAlone) {
  RenderJob job = testing::GeneratedBodyJob(
      80, {"l1", "depth_range", "mask_lit", "boulder_instance", "crater_rim", "terminator"});
  const std::unique_ptr<const Renderer> renderer = BuildRenderer(job, 2);
  // Camera A as the job has it; camera B elsewhere, with another sampling and fewer labels.
  const SceneDesc scene_a = job.scene;
  const GeometrySample sample_a = job.geometry.samples[0];
  SceneDesc scene_b = job.scene;
  scene_b.render.samples_per_pixel = 4;
  scene_b.outputs.labels = {"l1", "normal_camera"};
  GeometrySample sample_b = sample_a;
  sample_b.camera.position_m = {60.0, -40.0, 200.0};
  sample_b.camera.orientation =
      LookAt(sample_b.camera.position_m, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  const RenderedFrame alone_a = renderer->Render(scene_a, sample_a);
  const RenderedFrame alone_b = renderer->Render(scene_b, sample_b);
  ASSERT_GT(alone_a.stats.hit_pixels, 1000u);
  ASSERT_GT(cv::norm(alone_a.radiance, alone_b.radiance, cv::NORM_INF), 0.0);

  constexpr int kRounds = 4;
  std::vector<RenderedFrame> from_a(kRounds), from_b(kRounds);
  std::thread thread_a([&] {
    for (int i = 0; i < kRounds; ++i) from_a[i] = renderer->Render(scene_a, sample_a);
  });
  std::thread thread_b([&] {
    for (int i = 0; i < kRounds; ++i) from_b[i] = renderer->Render(scene_b, sample_b);
  });
  thread_a.join();
  thread_b.join();
  for (int i = 0; i < kRounds; ++i) {
    ExpectSameFrame(from_a[i], alone_a, "camera A");
    ExpectSameFrame(from_b[i], alone_b, "camera B");
  }
}

}  // namespace
}  // namespace celestim
