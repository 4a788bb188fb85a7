// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/lunar_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/procedural_body.h"
#include "render/radiometry.h"
#include "render/renderer.h"

namespace celestim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(KiefferStone, TermsByHand) {
  // g = 30° (0.5235988 rad in the polynomial, 30 in the exponentials), Φ = 0.5 rad, θ = 5°,
  // φ = −3°; each term written out from the published form.
  const double polynomial =
      -2.12504 - 1.65970 * 0.5235988 + 0.38409 * 0.2741557 - 0.20655 * 0.1435476;
  const double sun_longitude = 0.04052 * 0.5 + 0.01009 * 0.125 - 0.00388 * 0.03125;
  const double libration =
      0.00034115 * 5 - 0.0013425 * -3 + 0.00095906 * 0.5 * 5 + 0.00066229 * 0.5 * -3;
  const double opposition = 0.37206 * std::exp(-30 / 4.06054) - 0.10745 * std::exp(-30 / 12.8802) +
                            0.00347 * std::cos((30 + 30.5858) / 16.7498);
  const double expected = std::exp(polynomial + sun_longitude + libration + opposition);
  EXPECT_NEAR(KiefferStoneReflectance553(30 * kDeg, 0.5, 5.0, -3.0) / expected, 1.0, 1e-6);
  EXPECT_NEAR(expected, 0.05485, 2e-4);
  // Brighter towards full Moon: the opposition surge.
  EXPECT_GT(KiefferStoneReflectance553(2 * kDeg, 0, 0, 0),
            1.2 * KiefferStoneReflectance553(10 * kDeg, 0, 0, 0));
}

// A rendered full-size Moon at 384 400 km, with a lunar Hapke parameter set, against the
// Kieffer–Stone disk-equivalent reflectance: A_render = Σ L·Ω · π / (Ω_M E☉). This guards the
// radiometric chain of Moon renders (factors of π, 2, distance scaling), not the photometric fit:
// the parameter set is a typical one, so agreement is expected within ~30 %, not 1 %.
TEST(KiefferStone, RenderedMoonBrightnessWithinThirtyPercent) {
  constexpr double kMoonRadius_m = 1737.4e3, kMoonDistance_m = 384400e3;
  Renderer renderer;
  renderer.AddBody(
      std::make_shared<const TriangleMesh>(MakeGeodesicSphere(100, kMoonRadius_m)),
      ReflectanceDesc{
          "hapke", {{"w", 0.23}, {"b", -0.3}, {"theta_bar_deg", 20}, {"bs0", 1.0}, {"hs", 0.06}}},
      1,
      "moon");
  SceneDesc scene;
  scene.camera = CameraModel::FromFieldOfView(160, 160, 1.0 * kDeg);  // Moon ≈ 83 px across
  scene.sun.irradiance_W_m2 = 1361.0;
  scene.render.samples_per_pixel = 16;
  const double omega_moon = std::numbers::pi * std::pow(kMoonRadius_m / kMoonDistance_m, 2);
  for (double g_deg : {5.0, 10.0, 30.0, 60.0, 90.0}) {
    GeometrySample sample;
    sample.bodies.push_back(Pose{});
    sample.camera.position_m = {0, 0, -kMoonDistance_m};
    sample.sun.direction = Eigen::Vector3d(std::sin(g_deg * kDeg), 0, -std::cos(g_deg * kDeg));
    const cv::Mat image = renderer.Render(scene, sample).radiance;
    double irradiance = 0;
    for (int row = 0; row < image.rows; ++row) {
      for (int col = 0; col < image.cols; ++col) {
        irradiance +=
            image.at<float>(row, col) * PixelSolidAngle(scene.camera, {col + 0.5, row + 0.5});
      }
    }
    const double rendered = irradiance * std::numbers::pi / (omega_moon * 1361.0);
    const double reference = KiefferStoneReflectance553(g_deg * kDeg, g_deg * kDeg, 0, 0);
    std::printf("g = %4.0f deg: rendered A = %.5f, Kieffer-Stone A = %.5f, ratio %.3f\n",
                g_deg,
                rendered,
                reference,
                rendered / reference);
    EXPECT_GT(rendered / reference, 0.7) << g_deg;
    EXPECT_LT(rendered / reference, 1.3) << g_deg;
  }
}

}  // namespace
}  // namespace celestim
