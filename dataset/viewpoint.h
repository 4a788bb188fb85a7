// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Geometry of sampled viewpoints, in the inertial frame with the body centre at the origin.
// Each function takes its random numbers from a counter-based stream (core/random.h).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/frames.h"
#include "core/random.h"

namespace celestim {

// Uniform on the unit sphere (z uniform in [−1, 1], longitude uniform: Archimedes).
Eigen::Vector3d UniformUnitVector(SampleStream& stream);
// Uniform on SO(3) (Shoemake's method from three uniforms), unit norm.
Eigen::Quaterniond UniformRotation(SampleStream& stream);
// Position on a circular orbit of radius 1: inclination i, ascending node Ω, argument of
// latitude u (angle from the ascending node along the orbit).
Eigen::Vector3d OrbitDirection(double inclination_rad,
                               double ascending_node_rad,
                               double argument_of_latitude_rad);
// The unit vector towards the Sun that makes phase angle g with `to_camera` (unit, body →
// camera): s = cos g · v + sin g · (cos a · e1 + sin a · e2), e1, e2 an orthonormal basis of the
// plane normal to v (e1 in the plane of v and inertial +Z, or +X when v ∥ Z).
Eigen::Vector3d SunDirectionAtPhase(const Eigen::Vector3d& to_camera,
                                    double phase_rad,
                                    double azimuth_rad);
// Camera pose at `position_m` with its boresight (+Z) on the body centre (the origin), turned by
// `roll_rad` about the boresight from the orientation whose image "up" is closest to inertial +Z.
Pose CameraLookingAtOrigin(const Eigen::Vector3d& position_m, double roll_rad);

}  // namespace celestim
