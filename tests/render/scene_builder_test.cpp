// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The scene builder: one mesh per distinct shape, and a generated body always brings its
// boulders and craters (against a render whose features were added by hand).

#include "render/scene_builder.h"

#include <gtest/gtest.h>

#include "tests/support/generated_body.h"

namespace celestim {
namespace {

TEST(SceneBuilder, GeneratedBodyRendersWithItsBouldersAndCraterRims) {
  const RenderJob job = testing::GeneratedBodyJob(96, {"boulder_instance", "crater_rim"});
  const std::unique_ptr<Renderer> renderer = BuildRenderer(job, 2);
  EXPECT_GT(renderer->NumBoulders(0), 300);
  const RenderedFrame frame = renderer->Render(job.scene, job.geometry.samples[0]);
  EXPECT_GT(cv::countNonZero(frame.labels.at("boulder_instance")), 50);
  EXPECT_GT(cv::countNonZero(frame.labels.at("crater_rim")), 50);
  const cv::Mat with = testing::DirectRadiance(job, true);
  EXPECT_EQ(cv::norm(frame.radiance, with, cv::NORM_INF), 0.0);
  // The boulders change the image: a builder that dropped them would equal the bare surface.
  EXPECT_GT(testing::DifferingPixels(frame.radiance, testing::DirectRadiance(job, false), 0.02),
            50);
}

TEST(SceneBuilder, BodiesWithTheSameShapeShareOneMesh) {
  RenderJob job;
  BodyDesc body;
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.sphere_frequency = 4;
  for (const char* name : {"a", "b", "c"}) {
    body.name = name;
    job.bodies.push_back(body);
  }
  job.bodies[2].shape.sphere_radius_m = 2.0;
  GeometrySample s;
  s.bodies.resize(3);
  job.geometry.samples.push_back(s);
  BodyGeometryCache cache;
  const std::unique_ptr<Renderer> renderer = BuildRenderer(job, 1, &cache);
  EXPECT_EQ(renderer->NumBodies(), 3);
  EXPECT_EQ(renderer->NumMeshes(), 2);
  EXPECT_EQ(cache.TotalFaces(), 2u * 20 * 4 * 4);
  EXPECT_EQ(cache.Get(job.bodies[0]).mesh, cache.Get(job.bodies[1]).mesh);
}

}  // namespace
}  // namespace celestim
