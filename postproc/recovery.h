// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// From estimates made in S2 back to S0 quantities and positions (CORTO paper, Appendix A,
// A15–A19). The S0 ↔ S2 maps themselves are PostprocTransform's (postproc/transform.h).
//
// Angles [Φ1, Φ2] are the equatorial (azimuth) and elevation angles of a position [X, Y, Z]:
//   Φ1 = atan2(Y, X),  Φ2 = atan2(Z, √(X² + Y²)),  Ω(Φ1, Φ2, r) = r [cos Φ2 cos Φ1,
//   cos Φ2 sin Φ1, sin Φ2].
// The range ρ is the distance from the camera to the body's centre of mass (L1 range_m), so a
// position is ρ times the UNIT line of sight.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "core/camera_model.h"
#include "postproc/transform.h"

namespace celestim {

struct SphericalPosition {
  double phi1_rad = 0;  // equatorial angle Φ1
  double phi2_rad = 0;  // elevation angle Φ2
  double radius = 0;
};

// Φ1, Φ2 and the norm of a position; Φ1 = Φ2 = 0 at the origin.
SphericalPosition CartesianToSpherical(const Eigen::Vector3d& xyz);
// Ω of A16.
Eigen::Vector3d SphericalToCartesian(double phi1_rad, double phi2_rad, double radius);

// A15: a Cartesian estimate in S2 (any frame) as an S0 position.
Eigen::Vector3d RecoverCartesianS0(const PostprocTransform& transform,
                                   const Eigen::Vector3d& xyz_s2);
// A16: angles (unchanged by the pipeline, A13) and the S2 range to an S0 position.
Eigen::Vector3d RecoverSphericalS0(const PostprocTransform& transform,
                                   double phi1_rad,
                                   double phi2_rad,
                                   double range_s2);

// The optical observables of A17, A18: CoF in S0 from the stored CoB and an S2 estimate of δ, and
// the S0 range from an S2 estimate of ρ.
struct OpticalObservation {
  Eigen::Vector2d cof_s0_px = Eigen::Vector2d::Zero();
  double range_s0 = 0;
};
OpticalObservation RecoverObservation(const PostprocTransform& transform,
                                      const Eigen::Vector2d& delta_s2_px,
                                      double range_s2);

// A19 as printed: o^ImP = K⁻¹ [u, v, 1]ᵀ with K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] in
// celestim's pixel convention (cx, cy = OpenCV's + 0.5), normalised to a unit line of sight. It
// ignores lens distortion.
Eigen::Vector3d LineOfSightPinhole(const CameraModel& camera, const Eigen::Vector2d& pixel);
// A19 through celestim's camera model: K⁻¹ followed by the inverse Brown–Conrady distortion
// (CameraModel::Unproject), exact for a distorted lens where the bare K⁻¹ is not. Identical to
// LineOfSightPinhole when the distortion is zero.
Eigen::Vector3d LineOfSight(const CameraModel& camera, const Eigen::Vector2d& pixel);

// A17–A19 end to end: the body's centre of mass in the camera frame, ρ_S0 · LOS(CoF_S0).
Eigen::Vector3d RecoverPositionInCamera(const PostprocTransform& transform,
                                        const CameraModel& camera,
                                        const Eigen::Vector2d& delta_s2_px,
                                        double range_s2);

// The camera that would have taken the S2 image directly: the S0 → S2 pixel map is affine,
// u2 = s (u0 − o_u), so S2 is the same lens with fx, fy scaled by s and the principal point
// moved; distortion (in normalised coordinates) is unchanged. Projecting with it gives the S2
// labels exactly.
CameraModel CameraInS2(const CameraModel& camera_s0, const PostprocTransform& transform);
// The inverse: the S0 camera from the S2 one.
CameraModel CameraInS0(const CameraModel& camera_s2, const PostprocTransform& transform);

// The camera of an L1 record's "camera.intrinsics" (core/record_json.h). Throws ConfigError
// naming `file` and the field.
CameraModel CameraFromL1(const nlohmann::json& l1, const std::string& file);

}  // namespace celestim
