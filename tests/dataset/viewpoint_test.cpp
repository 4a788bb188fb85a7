// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "dataset/viewpoint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace celestim {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Viewpoint, UniformUnitVectorHasTheMomentsOfTheUniformSphere) {
  // Uniform on S²: E[x] = 0, E[z²] = 1/3, and the fraction with z > 0.5 is (1 − 0.5)/2 = 1/4.
  SampleStream stream(1, 2, 3);
  const int n = 200000;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double z2 = 0, cap = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d v = UniformUnitVector(stream);
    ASSERT_NEAR(v.norm(), 1.0, 1e-12);
    mean += v;
    z2 += v.z() * v.z();
    cap += v.z() > 0.5;
  }
  mean /= n;
  // Standard errors: sqrt(1/3 / n) ≈ 1.3e-3 for the mean, ~1e-3 for the others.
  EXPECT_LT(mean.norm(), 6e-3);
  EXPECT_NEAR(z2 / n, 1.0 / 3.0, 4e-3);
  EXPECT_NEAR(cap / n, 0.25, 4e-3);
}

TEST(Viewpoint, UniformRotationIsUniformOnSo3) {
  // For Haar-uniform R: E[R] = 0 and E[trace R] = 0, E[(trace R)²] = 1.
  SampleStream stream(9, 8, 7);
  const int n = 100000;
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
  double trace2 = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond q = UniformRotation(stream);
    ASSERT_NEAR(q.norm(), 1.0, 1e-12);
    const Eigen::Matrix3d r = q.toRotationMatrix();
    mean += r;
    trace2 += r.trace() * r.trace();
  }
  mean /= n;
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 1e-2);
  EXPECT_NEAR(trace2 / n, 1.0, 2e-2);
}

TEST(Viewpoint, SunDirectionMakesTheAskedPhaseAngle) {
  SampleStream stream(4, 5, 6);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d v = UniformUnitVector(stream);
    const double phase = kPi * stream.Next();
    const double azimuth = 2 * kPi * stream.Next();
    const Eigen::Vector3d s = SunDirectionAtPhase(v, phase, azimuth);
    EXPECT_NEAR(s.norm(), 1.0, 1e-12);
    EXPECT_NEAR(std::acos(std::clamp(s.dot(v), -1.0, 1.0)), phase, 1e-7);
  }
  // Along +Z the reference axis is +X: azimuth 0 puts the Sun in the x–z plane.
  const Eigen::Vector3d s = SunDirectionAtPhase(Eigen::Vector3d::UnitZ(), kPi / 2, 0);
  EXPECT_NEAR((s - Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
}

TEST(Viewpoint, CameraLooksAtTheOriginAndRollsAboutItsBoresight) {
  const Eigen::Vector3d position(3000, -4000, 1200);
  const Pose pose = CameraLookingAtOrigin(position, 0.0);
  const Eigen::Matrix3d r = pose.orientation.toRotationMatrix();
  // Camera +Z (boresight) in the inertial frame points from the camera to the origin.
  EXPECT_NEAR((r.col(2) - (-position.normalized())).norm(), 0, 1e-12);
  // The body centre projects onto the optical axis: camera-frame x = y = 0.
  const Eigen::Vector3d centre_in_camera = r.transpose() * (-position);
  EXPECT_NEAR(centre_in_camera.x(), 0, 1e-9);
  EXPECT_NEAR(centre_in_camera.y(), 0, 1e-9);
  // Image up (−Y) leans towards inertial +Z with no roll.
  EXPECT_GT((-r.col(1)).z(), 0);
  const double roll = 0.7;
  const Eigen::Matrix3d rolled =
      CameraLookingAtOrigin(position, roll).orientation.toRotationMatrix();
  EXPECT_NEAR((rolled.col(2) - r.col(2)).norm(), 0, 1e-12);
  EXPECT_NEAR(std::acos(rolled.col(0).dot(r.col(0))), roll, 1e-9);
}

TEST(Viewpoint, OrbitDirectionFollowsInclinationAndNode) {
  const double i = 0.3, node = 1.1;
  for (double u = 0; u < 2 * kPi; u += 0.25) {
    const Eigen::Vector3d p = OrbitDirection(i, node, u);
    EXPECT_NEAR(p.norm(), 1, 1e-12);
    EXPECT_NEAR(p.z(), std::sin(i) * std::sin(u), 1e-12);  // height above the reference plane
  }
  // u = 0 is the ascending node, on the reference plane at longitude Ω.
  const Eigen::Vector3d ascending = OrbitDirection(i, node, 0);
  EXPECT_NEAR(std::atan2(ascending.y(), ascending.x()), node, 1e-12);
}

}  // namespace
}  // namespace celestim
