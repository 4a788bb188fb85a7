// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A small generated body for tests that check every render path keeps a generated body's
// features: a 100 m sphere with a few large craters and a field of 3–6 m boulders, seen from
// 250 m above its +Z pole, and the pixels where its boulders and crater rims must show.

#include <cmath>
#include <memory>
#include <numbers>
#include <opencv2/core.hpp>

#include "core/frames.h"
#include "core/model_generator.h"
#include "core/render_job.h"
#include "render/renderer.h"

namespace celestim::testing {

inline std::shared_ptr<const ModelConfig> SmallGeneratedModel() {
  auto config = std::make_shared<ModelConfig>();
  config->seed = 7;
  config->base.semi_axes_m = {100.0, 100.0, 100.0};
  config->target_faces = 20000;
  CraterModel craters;
  craters.sfd = {12, 25.0, 50.0, 2.0};
  config->craters = craters;
  BoulderModel boulders;
  boulders.sfd = {400, 3.0, 6.0, 3.0};
  boulders.rock_meshes = 3;
  config->boulders = boulders;
  return config;
}

// A job of one sample: the generated body (Lambert, albedo 0.2) under a camera of `size_px`²
// looking down at its pole, 8-bit images, the `labels` asked for.
inline RenderJob GeneratedBodyJob(int size_px, const std::set<std::string>& labels) {
  RenderJob job;
  job.scene.camera = CameraModel::FromFieldOfView(size_px, size_px, 40.0 * std::numbers::pi / 180);
  job.scene.image.bit_depth = 8;
  job.scene.image.radiance_full_scale_W_m2_sr = 0.2 * 1361.0 / std::numbers::pi;
  job.scene.outputs.labels = labels;
  BodyDesc body;
  body.name = "generated";
  body.shape.kind = ShapeDesc::Kind::kGenerated;
  body.shape.model = SmallGeneratedModel();
  body.material.model = "lambert";
  body.material.parameters = {{"albedo", 0.2}};
  job.bodies.push_back(body);
  GeometrySample s;
  s.bodies.push_back(Pose{});
  s.camera.position_m = {0.0, 0.0, 250.0};
  s.camera.orientation =
      LookAt(s.camera.position_m, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  s.sun.direction = Eigen::Vector3d(0.4, 0.2, 1.0).normalized();
  job.geometry.samples.push_back(s);
  return job;
}

// Radiance of the job's sample rendered by hand: the surface only, or with its boulders and
// craters (AddSurfaceFeatures), without the scene builder under test.
inline cv::Mat DirectRadiance(const RenderJob& job, bool with_features) {
  const BodyDesc& desc = job.bodies.at(0);
  const auto generated = std::make_shared<const GeneratedBody>(GenerateBody(*desc.shape.model));
  Renderer renderer(2);
  const int id =
      renderer.AddBody(std::shared_ptr<const TriangleMesh>(generated, &generated->surface), desc);
  if (with_features) renderer.AddSurfaceFeatures(id, generated->boulders, generated->craters);
  SceneDesc scene = job.scene;
  scene.outputs.labels.clear();
  return renderer.Render(scene, job.geometry.samples.at(0)).radiance;
}

// Pixels where two images differ by more than `tolerance` (relative to the brighter's peak).
inline int DifferingPixels(const cv::Mat& a, const cv::Mat& b, double tolerance) {
  double peak = 0;
  cv::minMaxLoc(cv::max(a, b), nullptr, &peak);
  return cv::countNonZero(cv::abs(a - b) > tolerance * peak);
}

}  // namespace celestim::testing
