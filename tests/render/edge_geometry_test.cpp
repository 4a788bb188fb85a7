// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Extreme geometry: a Sun at or inside a body's position is refused with a message, the solar
// disk's angular radius stays finite at any distance, and a metre-scale boulder on a Moon-sized
// body seen from 10⁴ km casts the shadow that exact geometry gives.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/frames.h"
#include "core/model_features.h"
#include "core/procedural_body.h"
#include "render/radiometry.h"
#include "render/renderer.h"

namespace celestim {
namespace {

TEST(EdgeGeometry, ASunAtOrInsideTheBodyIsRefusedNamingIt) {
  Renderer renderer(1);
  BodyDesc body;
  body.name = "rock";
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(4, 1.0)), body);
  SceneDesc scene;
  scene.camera = CameraModel(16, 16, 40, 40, 8, 8);
  scene.sun.extended_disk = true;
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {0, 0, -5};
  for (const double sun_distance_m : {0.0, 1e8, kSolarRadius_m}) {
    sample.sun.direction.reset();
    sample.sun.position_m = Eigen::Vector3d(sun_distance_m, 0, 0);
    try {
      renderer.Render(scene, sample);
      FAIL() << "a Sun " << sun_distance_m << " m from the body was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("body 'rock'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("inside the Sun"), std::string::npos) << e.what();
    }
  }
  // Just outside the Sun's radius it renders, with finite values.
  sample.sun.position_m = Eigen::Vector3d(-2.0 * kSolarRadius_m, 0, -2.0 * kSolarRadius_m);
  const RenderedFrame frame = renderer.Render(scene, sample);
  EXPECT_TRUE(cv::checkRange(frame.radiance));
  double peak = 0;
  cv::minMaxLoc(frame.radiance, nullptr, &peak);
  EXPECT_GT(peak, 0.0);
}

TEST(EdgeGeometry, SolarAngularRadiusIsFiniteAtEveryDistance) {
  // At 1 au: R☉ / 1 au = 4.6505e-3 rad (16.0 arcmin).
  EXPECT_NEAR(SolarAngularRadius(kAstronomicalUnit_m), 4.6505e-3, 1e-6);
  EXPECT_DOUBLE_EQ(SolarAngularRadius(0.5 * kSolarRadius_m), std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(SolarAngularRadius(0.0), std::numbers::pi / 2);
  EXPECT_NEAR(SolarAngularRadius(2.0 * kSolarRadius_m), std::numbers::pi / 6, 1e-12);
}

// An axis-aligned cube of half-size `half_m` about the origin, faces outward.
TriangleMesh Cube(double half_m) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices_m.emplace_back(static_cast<float>(i & 1 ? half_m : -half_m),
                                 static_cast<float>(i & 2 ? half_m : -half_m),
                                 static_cast<float>(i & 4 ? half_m : -half_m));
  }
  // Two triangles per face, counter-clockwise seen from outside.
  const int quads[6][4] = {
      {0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.faces.emplace_back(q[0], q[1], q[2]);
    mesh.faces.emplace_back(q[0], q[2], q[3]);
  }
  return mesh;
}

// Where the ray origin + t·dir enters the axis-aligned box [lo, hi] (slab test), or −1.
double RayEntersBox(const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& dir,
                    const Eigen::Vector3d& lo,
                    const Eigen::Vector3d& hi) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const double a = (lo[k] - origin[k]) / dir[k], b = (hi[k] - origin[k]) / dir[k];
    t0 = std::max(t0, std::min(a, b));
    t1 = std::min(t1, std::max(a, b));
  }
  return t0 <= t1 ? t0 : -1;
}

TEST(EdgeGeometry, AMetreBoulderOnAMoonSizedBodyCastsItsShadowFrom1e4Km) {
  // A cube of Moon size (bounding radius 1737 km) with a 2 m cubic boulder on its top face,
  // seen straight down from 10⁴ km at 0.2 m per pixel, the Sun 25° above the face: the boulder's
  // shadow is 2 m / tan 25° = 4.3 m (21 px) long. Before shadow rays were traced in the body's
  // frame they started ≥ 6.6 m + 2⁻¹⁸ of the range (≈ 49 m here) above the ground, over the
  // boulder, and the shadow was lost.
  const double half_m = 1003000.0;  // bounding radius √3 · half = 1737 km
  const double boulder_m = 2.0;
  Renderer renderer(2);
  BodyDesc moon;
  moon.name = "moon";
  const int id = renderer.AddBody(std::make_shared<const TriangleMesh>(Cube(half_m)), moon);
  BoulderField field;
  field.rocks.push_back(std::make_shared<const TriangleMesh>(Cube(0.5)));
  Boulder boulder;
  boulder.id = 1;
  boulder.position_m = {0.0, 0.0, half_m + 0.5 * boulder_m};  // resting on the face z = half
  boulder.diameter_m = boulder_m;
  field.boulders.push_back(boulder);
  renderer.AddSurfaceFeatures(id, field, {});

  SceneDesc scene;
  const int size_px = 160;
  const double range_m = 1e7;
  const double focal_px = range_m / 0.2;
  scene.camera = CameraModel(size_px, size_px, focal_px, focal_px, 0.5 * size_px, 0.5 * size_px);
  scene.sun.irradiance_W_m2 = 1361.0;
  scene.outputs.labels = {"mask_lit", "mask_silhouette"};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  const Eigen::Vector3d target(0.0, 0.0, half_m);
  sample.camera.position_m = target + Eigen::Vector3d(0, 0, range_m);
  sample.camera.orientation = LookAt(sample.camera.position_m, target, Eigen::Vector3d::UnitY());
  const double elevation_rad = 25.0 * std::numbers::pi / 180.0, azimuth_rad = 0.6;
  const Eigen::Vector3d sun(std::cos(elevation_rad) * std::cos(azimuth_rad),
                            std::cos(elevation_rad) * std::sin(azimuth_rad),
                            std::sin(elevation_rad));
  sample.sun.direction = sun;
  const RenderedFrame frame = renderer.Render(scene, sample);
  const cv::Mat lit = frame.labels.at("mask_lit/moon");
  const cv::Mat seen = frame.labels.at("mask_silhouette/moon");

  // Exact geometry per pixel centre, in double: the ray meets the boulder or the face z = half;
  // a face point is in shadow when its ray to the Sun enters the boulder.
  const Eigen::Vector3d lo(-1, -1, half_m), hi(1, 1, half_m + boulder_m);
  const Eigen::Matrix3d inertial_from_camera = sample.camera.orientation.toRotationMatrix();
  cv::Mat truth_shadow(size_px, size_px, CV_8UC1, cv::Scalar(0));
  int ground_px = 0;
  for (int row = 0; row < size_px; ++row) {
    for (int col = 0; col < size_px; ++col) {
      const Eigen::Vector3d dir =
          inertial_from_camera * scene.camera.Unproject({col + 0.5, row + 0.5});
      if (RayEntersBox(sample.camera.position_m, dir, lo, hi) >= 0) continue;  // the boulder
      const double t = (half_m - sample.camera.position_m.z()) / dir.z();
      const Eigen::Vector3d ground = sample.camera.position_m + t * dir;
      ++ground_px;
      truth_shadow.at<std::uint8_t>(row, col) = RayEntersBox(ground, sun, lo, hi) >= 0 ? 255 : 0;
    }
  }
  ASSERT_EQ(cv::countNonZero(seen), size_px * size_px);  // the face fills the frame
  const cv::Mat rendered_shadow = seen & ~lit;
  const int truth_px = cv::countNonZero(truth_shadow);
  const int rendered_px = cv::countNonZero(rendered_shadow);
  std::printf(
      "boulder shadow at 1e4 km on a Moon-sized body: %d px rendered, %d px exact (of %d)\n",
      rendered_px,
      truth_px,
      ground_px);
  ASSERT_GT(truth_px, 150);
  EXPECT_NEAR(rendered_px, truth_px, 0.1 * truth_px);
  // Float ray–triangle arithmetic at 10⁷ m places camera-ray hits within ~1 m: every shadow
  // pixel lies within 3 px (0.6 m) of the other's shadow.
  const cv::Mat near = cv::getStructuringElement(cv::MORPH_RECT, {7, 7});
  cv::Mat truth_grown, rendered_grown;
  cv::dilate(truth_shadow, truth_grown, near);
  cv::dilate(rendered_shadow, rendered_grown, near);
  EXPECT_EQ(cv::countNonZero(rendered_shadow & ~truth_grown), 0);
  EXPECT_EQ(cv::countNonZero(truth_shadow & ~rendered_grown), 0);
}

}  // namespace
}  // namespace celestim
