// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Extreme geometry: a Sun at or inside a body's position is refused with a message, and the
// solar disk's angular radius stays finite at any distance.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/errors.h"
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

}  // namespace
}  // namespace celestim
