// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "postproc/recovery.h"

#include <cmath>

#include "core/json_reader.h"
#include "core/record_json.h"

namespace celestim {

SphericalPosition CartesianToSpherical(const Eigen::Vector3d& xyz) {
  return {std::atan2(xyz.y(), xyz.x()), std::atan2(xyz.z(), xyz.head<2>().norm()), xyz.norm()};
}

// Ω of A16.
Eigen::Vector3d SphericalToCartesian(double phi1_rad, double phi2_rad, double radius) {
  const double c2 = std::cos(phi2_rad);
  return radius *
         Eigen::Vector3d(c2 * std::cos(phi1_rad), c2 * std::sin(phi1_rad), std::sin(phi2_rad));
}

Eigen::Vector3d RecoverCartesianS0(const PostprocTransform& transform,
                                   const Eigen::Vector3d& xyz_s2) {
  return transform.PositionS2ToS0(xyz_s2);  // A15
}

Eigen::Vector3d RecoverSphericalS0(const PostprocTransform& transform,
                                   double phi1_rad,
                                   double phi2_rad,
                                   double range_s2) {
  return SphericalToCartesian(phi1_rad, phi2_rad, transform.LengthS2ToS0(range_s2));  // A16
}

OpticalObservation RecoverObservation(const PostprocTransform& transform,
                                      const Eigen::Vector2d& delta_s2_px,
                                      double range_s2) {
  // A17: CoF = CoB_S0 + δ_S2 γ/M; A18: ρ_S0 = ρ_S2 γ/M.
  return {transform.cob_s0_px + transform.OffsetS2ToS0(delta_s2_px),
          transform.LengthS2ToS0(range_s2)};
}

Eigen::Vector3d LineOfSightPinhole(const CameraModel& camera, const Eigen::Vector2d& pixel) {
  // K⁻¹ [u, v, 1]ᵀ written out: K is upper triangular with no skew.
  const Eigen::Vector3d o_imp(
      (pixel.x() - camera.cx()) / camera.fx(), (pixel.y() - camera.cy()) / camera.fy(), 1.0);
  return o_imp.normalized();
}

Eigen::Vector3d LineOfSight(const CameraModel& camera, const Eigen::Vector2d& pixel) {
  return camera.Unproject(pixel);
}

Eigen::Vector3d RecoverPositionInCamera(const PostprocTransform& transform,
                                        const CameraModel& camera,
                                        const Eigen::Vector2d& delta_s2_px,
                                        double range_s2) {
  const OpticalObservation o = RecoverObservation(transform, delta_s2_px, range_s2);
  return o.range_s0 * LineOfSight(camera, o.cof_s0_px);
}

CameraModel CameraInS2(const CameraModel& camera_s0, const PostprocTransform& transform) {
  const Eigen::Vector2d principal_s2 = transform.S0ToS2({camera_s0.cx(), camera_s0.cy()});
  return CameraModel(transform.output_width_px,
                     transform.output_height_px,
                     transform.LengthS0ToS2(camera_s0.fx()),
                     transform.LengthS0ToS2(camera_s0.fy()),
                     principal_s2.x(),
                     principal_s2.y(),
                     camera_s0.distortion());
}

CameraModel CameraInS0(const CameraModel& camera_s2, const PostprocTransform& transform) {
  const Eigen::Vector2d principal_s0 = transform.S2ToS0({camera_s2.cx(), camera_s2.cy()});
  return CameraModel(transform.source_width_px,
                     transform.source_height_px,
                     transform.LengthS2ToS0(camera_s2.fx()),
                     transform.LengthS2ToS0(camera_s2.fy()),
                     principal_s0.x(),
                     principal_s0.y(),
                     camera_s2.distortion());
}

CameraModel CameraFromL1(const nlohmann::json& l1, const std::string& file) {
  return ReadCameraIntrinsicsJson(JsonReader(l1, file).Child("camera").Child("intrinsics"));
}

}  // namespace celestim
