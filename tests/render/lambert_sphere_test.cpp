// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// A Lambertian unit sphere against its analytic image: per-pixel radiance albedo·cos(i)/π·E at the
// point where each pixel's ray meets the exact sphere, and the silhouette radius f·R/√(D² − R²).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "core/procedural_body.h"
#include "render/renderer.h"

namespace celestim {
namespace {

constexpr double kAlbedo = 0.2;
constexpr double kIrradiance = 1000.0;
constexpr double kDistance = 5.0;  // camera to sphere centre, sphere radius 1
constexpr int kSize = 512;
// Focal length putting the limb at 200 px from the image centre.
const double kFocalPx = 200.0 * std::sqrt(kDistance * kDistance - 1.0);

// Where the ray from `origin` along unit `dir` first meets the unit sphere at the origin.
std::optional<Eigen::Vector3d> HitUnitSphere(const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& dir) {
  const double b = origin.dot(dir);
  const double c = origin.squaredNorm() - 1.0;
  const double discriminant = b * b - c;
  if (discriminant < 0) return std::nullopt;
  return origin + (-b - std::sqrt(discriminant)) * dir;
}

struct SphereScene {
  SceneDesc scene;
  GeometrySample sample;
};

SphereScene MakeSphereScene(double phase_rad) {
  SphereScene s;
  s.scene.camera = CameraModel(kSize, kSize, kFocalPx, kFocalPx, kSize / 2.0, kSize / 2.0);
  s.scene.sun.irradiance_W_m2 = kIrradiance;
  s.sample.camera.position_m = {0, 0, -kDistance};  // camera frame = inertial frame
  s.sample.bodies.push_back(Pose{});
  // The camera is along −Z from the sphere; the Sun is turned by the phase angle towards +X.
  s.sample.sun.direction = Eigen::Vector3d(std::sin(phase_rad), 0, -std::cos(phase_rad));
  return s;
}

class LambertSphere : public ::testing::TestWithParam<double> {
 protected:
  static void SetUpTestSuite() {
    // 20·100² = 200 000 flat facets, vertices on the sphere.
    mesh_ = std::make_shared<const TriangleMesh>(MakeGeodesicSphere(/*frequency=*/100));
  }
  static std::shared_ptr<const TriangleMesh> mesh_;
};
std::shared_ptr<const TriangleMesh> LambertSphere::mesh_;

TEST_P(LambertSphere, RadianceAndSilhouetteMatchAnalytic) {
  const double phase_rad = GetParam() * std::numbers::pi / 180.0;
  const SphereScene s = MakeSphereScene(phase_rad);
  Renderer renderer;
  renderer.AddBody(mesh_, ReflectanceDesc{"lambert", {{"albedo", kAlbedo}}}, 1);
  const RenderedFrame frame = renderer.Render(s.scene, s.sample);

  const double peak = kAlbedo * kIrradiance / std::numbers::pi;
  const Eigen::Vector3d origin = s.sample.camera.position_m;
  const Eigen::Vector3d sun = *s.sample.sun.direction;
  auto cos_incidence_at = [&](double u, double v) -> std::optional<double> {
    const auto hit = HitUnitSphere(origin, s.scene.camera.Unproject({u, v}));
    if (!hit) return std::nullopt;
    return hit->dot(sun);
  };
  int compared = 0, compared_bright = 0;
  double worst_absolute = 0, worst_relative = 0;
  for (int row = 0; row < kSize; ++row) {
    for (int col = 0; col < kSize; ++col) {
      const double u = col + 0.5, v = row + 0.5;
      // Keep pixels at least 2 px from the limb and from the terminator.
      bool interior = true;
      for (double du : {-2.0, 0.0, 2.0}) {
        for (double dv : {-2.0, 0.0, 2.0}) {
          const auto c = cos_incidence_at(u + du, v + dv);
          interior &= c.has_value() && *c > 0;
        }
      }
      if (!interior) continue;
      const double cos_i = *cos_incidence_at(u, v);
      const double expected = kAlbedo * cos_i / std::numbers::pi * kIrradiance;
      const double rendered = frame.radiance.at<float>(row, col);
      worst_absolute = std::max(worst_absolute, std::abs(rendered - expected) / peak);
      ++compared;
      if (cos_i >= 0.7) {
        worst_relative = std::max(worst_relative, std::abs(rendered - expected) / expected);
        ++compared_bright;
      }
    }
  }
  ASSERT_GT(compared, 500);
  // Flat facets tilt the normal by up to ~0.0064 rad, so the radiance error is below 1 % of the
  // peak everywhere, and below 1 % of the local value where cos i ≥ 0.7 (error ≈ tan i · tilt).
  EXPECT_LT(worst_absolute, 0.01) << compared << " pixels";
  if (compared_bright > 0) {
    EXPECT_LT(worst_relative, 0.01) << compared_bright << " pixels";
  }

  const double analytic_radius_px = kFocalPx / std::sqrt(kDistance * kDistance - 1.0);
  const double measured_radius_px = std::sqrt(frame.stats.hit_pixels / std::numbers::pi);
  EXPECT_NEAR(measured_radius_px, analytic_radius_px, 0.5);
  std::printf(
      "phase %5.1f deg: %d px, worst |error| %.4f of peak; %d px with cos i >= 0.7, worst "
      "relative error %.4f; silhouette radius %.3f px (analytic %.3f)\n",
      GetParam(),
      compared,
      worst_absolute,
      compared_bright,
      worst_relative,
      measured_radius_px,
      analytic_radius_px);
}

INSTANTIATE_TEST_SUITE_P(PhaseAngles,
                         LambertSphere,
                         ::testing::Values(0.0, 30.0, 90.0, 150.0),
                         [](const auto& info) {
                           return "phase_" + std::to_string(static_cast<int>(info.param)) + "deg";
                         });

// Pixels twice as tall as wide (fy = fx / 2): the silhouette is the ellipse of semi-axes
// fx·R/√(D² − R²) across and fy·R/√(D² − R²) down, and the radiance at each pixel is still the
// analytic value where its ray meets the sphere.
TEST_F(LambertSphere, NonSquarePixelsGiveTheAnalyticEllipse) {
  SphereScene s = MakeSphereScene(0.3);
  s.scene.camera =
      CameraModel(kSize, kSize / 2, kFocalPx, kFocalPx / 2.0, kSize / 2.0, kSize / 4.0);
  Renderer renderer;
  renderer.AddBody(mesh_, ReflectanceDesc{"lambert", {{"albedo", kAlbedo}}}, 1);
  const RenderedFrame frame = renderer.Render(s.scene, s.sample);
  const double semi_x_px = kFocalPx / std::sqrt(kDistance * kDistance - 1.0);
  const double semi_y_px = semi_x_px / 2.0;
  // Area of the ellipse, and its widest row and tallest column.
  EXPECT_NEAR(frame.stats.hit_pixels / (std::numbers::pi * semi_x_px * semi_y_px), 1.0, 0.01);
  int widest = 0, tallest = 0;
  const cv::Mat lit = frame.radiance > 0;
  for (int row = 0; row < lit.rows; ++row)
    widest = std::max(widest, cv::countNonZero(lit.row(row)));
  for (int col = 0; col < lit.cols; ++col)
    tallest = std::max(tallest, cv::countNonZero(lit.col(col)));
  EXPECT_NEAR(widest, 2 * semi_x_px, 2.0);
  EXPECT_NEAR(tallest, 2 * semi_y_px, 2.0);
  // The centre pixel's radiance: the ray through it meets the sphere where cos i is known.
  const Eigen::Vector3d dir = s.scene.camera.Unproject({kSize / 2.0 + 40.5, kSize / 4.0 - 20.5});
  const auto hit = HitUnitSphere(s.sample.camera.position_m, dir);
  ASSERT_TRUE(hit);
  const double expected =
      kAlbedo * hit->dot(*s.sample.sun.direction) / std::numbers::pi * kIrradiance;
  EXPECT_NEAR(frame.radiance.at<float>(kSize / 4 - 21, kSize / 2 + 40) / expected, 1.0, 0.01);
}

TEST(Renderer, EmptyViewIsBlack) {
  SphereScene s = MakeSphereScene(0.3);
  s.sample.bodies[0].position_m = {100, 0, 0};  // far outside the field of view
  Renderer renderer;
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(8)),
                   ReflectanceDesc{"lambert", {{"albedo", kAlbedo}}},
                   1);
  const RenderedFrame frame = renderer.Render(s.scene, s.sample);
  EXPECT_EQ(frame.stats.hit_pixels, 0u);
  EXPECT_EQ(cv::countNonZero(frame.radiance), 0);
}

TEST(Renderer, BodyShadowsAnother) {
  // A small sphere between the Sun and a big one casts a shadow centred on the Sun line.
  SphereScene s = MakeSphereScene(0.0);
  s.scene.camera = CameraModel(kSize, kSize, 2000, 2000, kSize / 2.0, kSize / 2.0);
  s.sample.sun.direction = Eigen::Vector3d(0, 0, -1);  // from behind the camera
  s.sample.camera.position_m = {0, 0, -20};
  Pose occluder;
  occluder.position_m = {0.5, 0, -3};  // on the Sun line through (0.5, 0, ~-0.87) on the big body
  s.sample.bodies.push_back(occluder);
  Renderer renderer;
  const ReflectanceDesc lambert{"lambert", {{"albedo", kAlbedo}}};
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(40)), lambert, 1);
  auto small = std::make_shared<TriangleMesh>(MakeGeodesicSphere(20));
  small->Scale(0.2);
  renderer.AddBody(small, lambert, 2);
  // Seen from the side, so that the shadow is not hidden behind the occluder.
  s.sample.camera.position_m = {-10, 0, -17.3};
  s.sample.camera.orientation = LookAt(s.sample.camera.position_m, {0, 0, 0}, {0, -1, 0});
  const RenderedFrame side = renderer.Render(s.scene, s.sample);
  s.scene.render.shadows = false;
  const RenderedFrame side_unshadowed = renderer.Render(s.scene, s.sample);
  cv::Mat darkened = (side_unshadowed.radiance - side.radiance) > 1e-3f;
  // Shadow centroid where the Sun line through the occluder meets the big sphere.
  const cv::Moments m = cv::moments(darkened, true);
  ASSERT_GT(m.m00, 100);
  const Eigen::Vector3d shadow_centre(0.5, 0, -std::sqrt(1 - 0.25));
  const Eigen::Matrix3d camera_from_inertial =
      s.sample.camera.orientation.toRotationMatrix().transpose();
  const auto expected =
      s.scene.camera.Project(camera_from_inertial * (shadow_centre - s.sample.camera.position_m));
  ASSERT_TRUE(expected);
  // The shadow on a curved surface is not symmetric, so allow a few pixels.
  EXPECT_NEAR(m.m10 / m.m00 + 0.5, expected->x(), 4.0);  // moments: centres at integers
  EXPECT_NEAR(m.m01 / m.m00 + 0.5, expected->y(), 4.0);
}

}  // namespace
}  // namespace celestim
