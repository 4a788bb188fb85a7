// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "dataset/viewpoint.h"

#include <cmath>
#include <numbers>

namespace celestim {
namespace {

// A unit vector not parallel to `v`: +Z unless v is within ~8° of it, then +X.
Eigen::Vector3d ReferenceAxis(const Eigen::Vector3d& v) {
  return std::abs(v.z()) < 0.99 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
}

}  // namespace

Eigen::Vector3d UniformUnitVector(SampleStream& stream) {
  const double z = 2.0 * stream.Next() - 1.0;
  const double longitude = 2.0 * std::numbers::pi * stream.Next();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(longitude), r * std::sin(longitude), z};
}

Eigen::Quaterniond UniformRotation(SampleStream& stream) {
  const double u1 = stream.Next(), u2 = stream.Next(), u3 = stream.Next();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t2 = 2.0 * std::numbers::pi * u2, t3 = 2.0 * std::numbers::pi * u3;
  Eigen::Quaterniond q(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3));
  q.normalize();
  return q;
}

Eigen::Vector3d OrbitDirection(double inclination_rad,
                               double ascending_node_rad,
                               double argument_of_latitude_rad) {
  const Eigen::Vector3d in_orbit_plane(
      std::cos(argument_of_latitude_rad), std::sin(argument_of_latitude_rad), 0.0);
  const Eigen::Matrix3d rotation =
      (Eigen::AngleAxisd(ascending_node_rad, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(inclination_rad, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return rotation * in_orbit_plane;
}

Eigen::Vector3d SunDirectionAtPhase(const Eigen::Vector3d& to_camera,
                                    double phase_rad,
                                    double azimuth_rad) {
  const Eigen::Vector3d v = to_camera.normalized();
  const Eigen::Vector3d reference = ReferenceAxis(v);
  const Eigen::Vector3d e1 = (reference - reference.dot(v) * v).normalized();
  const Eigen::Vector3d e2 = v.cross(e1);
  return (std::cos(phase_rad) * v +
          std::sin(phase_rad) * (std::cos(azimuth_rad) * e1 + std::sin(azimuth_rad) * e2))
      .normalized();
}

Pose CameraLookingAtOrigin(const Eigen::Vector3d& position_m, double roll_rad) {
  Pose pose;
  pose.position_m = position_m;
  const Eigen::Vector3d boresight = -position_m.normalized();
  const Eigen::Quaterniond look =
      LookAt(position_m, Eigen::Vector3d::Zero(), ReferenceAxis(boresight));
  pose.orientation = (look * Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ())).normalized();
  return pose;
}

}  // namespace celestim
