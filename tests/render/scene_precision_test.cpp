// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Rendering is camera-relative: moving the whole scene far from the inertial origin changes
// nothing, and one thread gives the same image as many.

#include <gtest/gtest.h>

#include "core/procedural_body.h"
#include "render/renderer.h"

namespace celestim {
namespace {

struct Fixture {
  SceneDesc scene;
  GeometrySample sample;
  std::shared_ptr<const TriangleMesh> mesh;
};

Fixture MakeAsteroidView() {
  Fixture f;
  f.scene.camera = CameraModel::FromFieldOfView(256, 256, /*fov_rad=*/0.5);
  ProceduralAsteroidOptions options;
  options.seed = 3;
  options.frequency = 40;
  f.mesh = std::make_shared<const TriangleMesh>(MakeProceduralAsteroid(options));
  // Positions are multiples of 1/4 m, exactly representable at 1e12 m too (ulp 1.2e-4 m).
  f.sample.camera.position_m = {123.5, -2987.25, 55.75};
  f.sample.camera.orientation = LookAt(f.sample.camera.position_m, {10, 0, -20}, {0.1, 0, 1});
  Pose body;
  body.position_m = {0.25, -0.5, 0.75};
  body.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  f.sample.bodies.push_back(body);
  f.sample.sun.direction = Eigen::Vector3d(-0.6, -0.55, 0.58).normalized();
  return f;
}

cv::Mat Render(const Fixture& f, const GeometrySample& sample, int threads = 0) {
  Renderer renderer(threads);
  renderer.AddBody(f.mesh, ReflectanceDesc{"lambert", {{"albedo", 0.1}}}, 1);
  return renderer.Render(f.scene, sample).radiance;
}

TEST(ScenePrecision, TranslationBy1e12mChangesNothing) {
  const Fixture f = MakeAsteroidView();
  const cv::Mat reference = Render(f, f.sample);
  double peak = 0;
  cv::minMaxLoc(reference, nullptr, &peak);
  ASSERT_GT(peak, 0);
  ASSERT_GT(cv::countNonZero(reference), 5000);
  for (int axis = 0; axis < 3; ++axis) {
    GeometrySample moved = f.sample;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    offset[axis] = 1e12;
    moved.camera.position_m += offset;
    moved.bodies[0].position_m += offset;
    const cv::Mat image = Render(f, moved);
    EXPECT_LE(cv::norm(image, reference, cv::NORM_INF), 1e-4 * peak) << "axis " << axis;
  }
}

TEST(ScenePrecision, OneThreadEqualsAll) {
  const Fixture f = MakeAsteroidView();
  EXPECT_EQ(cv::norm(Render(f, f.sample, 1), Render(f, f.sample, 0), cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace celestim
