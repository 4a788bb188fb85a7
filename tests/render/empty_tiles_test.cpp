// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Tiles whose rays cannot meet a body are not traced: the image, the labels and the hit count
// are bit for bit those of tracing every pixel, with far fewer rays, for a small off-centre body
// seen through a strongly distorted lens with a wide Gaussian filter, for boulders standing out
// of the surface's bounding sphere, for a camera close above the surface, and with adaptive
// sampling.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>

#include "core/frames.h"
#include "core/procedural_body.h"
#include "render/renderer.h"
#include "tests/support/same_frames.h"

namespace celestim {
namespace {

BodyDesc Ball() {
  BodyDesc body;
  body.name = "ball";
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.smooth_normals = true;
  body.material = {"lommel_seeliger", {{"albedo", 0.2}}};
  return body;
}

// Renders with and without skipping and checks that everything but the ray count agrees.
void ExpectSameFrames(Renderer& renderer,
                      const SceneDesc& scene,
                      const GeometrySample& sample,
                      double max_traced_fraction) {
  renderer.SetSkipEmptyTiles(false);
  const RenderedFrame every = renderer.Render(scene, sample);
  renderer.SetSkipEmptyTiles(true);
  const RenderedFrame skipped = renderer.Render(scene, sample);
  ASSERT_GT(every.stats.hit_pixels, 0u);
  testing::ExpectIdenticalFrames(every, skipped);
  EXPECT_LE(static_cast<double>(skipped.stats.primary_rays),
            max_traced_fraction * static_cast<double>(every.stats.primary_rays));
}

TEST(EmptyTiles, SmallBodyThroughDistortedLensWithWideFilter) {
  Renderer renderer(2);
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(24, 50.0)), Ball());
  SceneDesc scene;
  // Barrel distortion of several pixels at the edge, and samples reaching 6 px outside their
  // pixel (more than a tile's circumscribed cone covers): both must widen the tiles' cones.
  scene.camera = CameraModel(320, 240, 400, 400, 160, 120, {-0.25, 0.05, 0, 0.002, -0.001});
  scene.render.samples_per_pixel = 4;
  scene.render.gaussian_filter = true;
  scene.render.filter_sigma_px = 2.0;
  scene.outputs.labels = {"mask_silhouette", "depth_range", "l1"};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  // The body ~26 px across, near the lower right corner where distortion is largest.
  sample.bodies[0].position_m = {0.55 * 1500.0 * 160.0 / 400.0, 0.5 * 1500.0 * 120.0 / 400.0, 0};
  sample.camera.position_m = {0, 0, -1500};
  sample.sun.direction = Eigen::Vector3d(0.3, -0.4, -1.0).normalized();
  ExpectSameFrames(renderer, scene, sample, 0.1);
}

TEST(EmptyTiles, AdaptiveSamplingRefinesTheSamePixels) {
  // Adaptive sampling skips untraced tiles in its first pass and, in its second, tiles that with
  // their eight neighbours hold only background: the refined pixels are the same, among them
  // background pixels that border the body across a tile edge.
  Renderer renderer(2);
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(24, 50.0)), Ball());
  SceneDesc scene;
  scene.camera = CameraModel(320, 240, 400, 400, 160, 120, {-0.25, 0.05, 0, 0.002, -0.001});
  scene.render.error_target = ErrorTargetDesc{};
  scene.render.error_target->relative = 0.1;
  scene.outputs.labels = {"mask_silhouette"};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.bodies[0].position_m = {0.55 * 1500.0 * 160.0 / 400.0, 0.5 * 1500.0 * 120.0 / 400.0, 0};
  sample.camera.position_m = {0, 0, -1500};
  sample.sun.direction = Eigen::Vector3d(0.3, -0.4, -1.0).normalized();
  renderer.SetSkipEmptyTiles(false);
  const RenderedFrame every = renderer.Render(scene, sample);
  renderer.SetSkipEmptyTiles(true);
  const RenderedFrame skipped = renderer.Render(scene, sample);
  EXPECT_GT(every.stats.refined_pixels, 100u);
  EXPECT_EQ(skipped.stats.refined_pixels, every.stats.refined_pixels);
  testing::ExpectIdenticalFrames(every, skipped);
  EXPECT_LE(static_cast<double>(skipped.stats.primary_rays),
            0.5 * static_cast<double>(every.stats.primary_rays));
}

TEST(EmptyTiles, BouldersOutsideTheSurfaceSphereAreTraced) {
  Renderer renderer(2);
  const int id =
      renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(16, 10.0)), Ball());
  BoulderField field;
  field.rocks.push_back(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(4, 0.5)));
  Boulder tall;  // a 12 m rock whose top stands 10 m above the 10 m sphere, seen side on
  tall.id = 1;
  tall.position_m = {0, 14.0, 0};
  tall.diameter_m = 12.0;
  field.boulders.push_back(tall);
  renderer.AddSurfaceFeatures(id, field, {});
  SceneDesc scene;
  scene.camera = CameraModel::FromFieldOfView(256, 256, 0.2);
  scene.outputs.labels = {"boulder_instance", "mask_silhouette"};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {-400, 0, 0};
  sample.camera.orientation =
      LookAt(sample.camera.position_m, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  sample.sun.direction = Eigen::Vector3d(-1, 0.2, 0.1).normalized();
  ExpectSameFrames(renderer, scene, sample, 0.5);
  const RenderedFrame frame = renderer.Render(scene, sample);
  EXPECT_GT(cv::countNonZero(frame.labels.at("boulder_instance")), 50);
}

TEST(EmptyTiles, CameraJustAboveTheSurfaceLooksAtTheHorizon) {
  Renderer renderer(2);
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(64, 1000.0)), Ball());
  SceneDesc scene;
  scene.camera = CameraModel::FromFieldOfView(128, 128, 1.0);
  scene.outputs.labels = {"mask_silhouette"};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {0, 0, 1010};  // 10 m up, inside the facets' bounding margin
  sample.camera.orientation =
      LookAt(sample.camera.position_m, Eigen::Vector3d(5000, 0, 700), Eigen::Vector3d::UnitZ());
  sample.sun.direction = Eigen::Vector3d(0.2, 0.3, 1).normalized();
  ExpectSameFrames(renderer, scene, sample, 1.0);
}

}  // namespace
}  // namespace celestim
