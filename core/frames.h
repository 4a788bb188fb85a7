// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Frames, poses and the quaternion convention used everywhere in celestim.
//
// * One shared inertial frame "I" holds the camera, every body and the Sun (CORTO paper, Fig. 2).
//   Positions are in metres, in double precision.
// * Quaternions are scalar first, [w, x, y, z], unit norm, and rotate vectors from the frame they
//   belong to INTO the inertial frame: for a body with orientation q_B,
//     v_in_inertial = R(q_B) · v_in_body.
//   (Same as CORTO's geometry files and Blender's rotation_quaternion: an active rotation of the
//   local axes into the world.) Eigen::Quaterniond(w, x, y, z) takes the same order; note that its
//   coeffs() storage order is [x, y, z, w].
// * The camera frame "C" follows OpenCV: +Z is the boresight, +X points right in the image, +Y
//   points down. (CORTO/Blender cameras look along −Z with +Y up; core/corto_import.h converts.)
// * Body frame "B": the shape model's own body-fixed frame, origin at the centre of mass.
// * Transforms are named target_from_source: camera_from_body maps x_in_body to x_in_camera.
//
// Rendering works in the camera frame (camera at the origin): the camera-relative position of a
// body is formed in double before anything is turned into float, so a scene translated by 1e12 m
// renders the same image.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/errors.h"

namespace celestim {

// Rigid transform x_in_target = rotation · x_in_source + translation.
struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  RigidTransform Inverse() const {
    return {rotation.transpose(), -rotation.transpose() * translation};
  }
  RigidTransform operator*(const RigidTransform& rhs) const {
    return {rotation * rhs.rotation, rotation * rhs.translation + translation};
  }
  // Directions (and normals: rotations preserve them) ignore the translation.
  Eigen::Vector3d RotateDirection(const Eigen::Vector3d& d) const { return rotation * d; }
};

// Pose of a frame F in the inertial frame: position of its origin and q_F (F → inertial).
//
// Rates (zero unless a Geometry gives them) hold over one exposure: the frame moves at
// velocity_m_s and turns at angular_velocity_rad_s, both in the INERTIAL frame, so that at a time
// dt after the pose's own time, position = position_m + v·dt and R(q(dt)) = Exp(ω·dt) · R(q).
struct Pose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();

  // inertial_from_frame: x_in_inertial = R(q) · x_in_frame + position.
  RigidTransform InertialFromFrame() const { return {orientation.toRotationMatrix(), position_m}; }
  bool Moves() const { return !velocity_m_s.isZero(0) || !angular_velocity_rad_s.isZero(0); }
  // The pose dt_s seconds later (earlier for dt_s < 0), rates unchanged.
  Pose At(double dt_s) const {
    Pose later = *this;
    later.position_m = position_m + velocity_m_s * dt_s;
    const double angle_rad = angular_velocity_rad_s.norm() * dt_s;
    if (angle_rad != 0) {
      later.orientation =
          (Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, angular_velocity_rad_s.normalized())) *
           orientation)
              .normalized();
    }
    return later;
  }
};

// camera_from_body computed in camera-relative double precision: the difference of the two
// inertial positions is taken first, so large common offsets cancel exactly.
inline RigidTransform CameraFromBody(const Pose& camera, const Pose& body) {
  const Eigen::Matrix3d camera_from_inertial = camera.orientation.toRotationMatrix().transpose();
  const Eigen::Vector3d body_minus_camera_in_inertial = body.position_m - camera.position_m;
  return {camera_from_inertial * body.orientation.toRotationMatrix(),
          camera_from_inertial * body_minus_camera_in_inertial};
}

// Orientation (camera → inertial) of a camera at `eye_m` whose boresight (+Z) points at
// `target_m`, with image "up" (−Y) as close as possible to `up` (which must not be parallel to
// the boresight).
inline Eigen::Quaterniond LookAt(const Eigen::Vector3d& eye_m,
                                 const Eigen::Vector3d& target_m,
                                 const Eigen::Vector3d& up) {
  const Eigen::Vector3d view = target_m - eye_m;
  if (!(view.norm() > 0)) throw InputError("LookAt: the eye and the target are the same point");
  const Eigen::Vector3d z = view.normalized();
  const Eigen::Vector3d side = z.cross(up);
  // An up vector along the view leaves the roll undefined (and normalising a zero vector gives
  // NaN): refuse it rather than return a NaN orientation.
  if (!(side.norm() > 1e-9 * up.norm())) {
    throw InputError("LookAt: the up vector is parallel to the viewing direction (or zero)");
  }
  const Eigen::Vector3d x = side.normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d inertial_from_camera;
  inertial_from_camera << x, y, z;
  return Eigen::Quaterniond(inertial_from_camera).normalized();
}

// Scalar-first quaternion from 4 numbers [w, x, y, z] (not normalised here).
inline Eigen::Quaterniond QuaternionFromWxyz(double w, double x, double y, double z) {
  return Eigen::Quaterniond(w, x, y, z);
}

}  // namespace celestim
