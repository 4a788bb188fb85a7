// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The JSON spelling of the records that several file formats and the HIL protocol share, written
// and read in one place so that every file says a pose and a camera the same way.
//
//   pose:        {"position_m": [x, y, z], "orientation": [w, x, y, z]}
//                (core/frames.h: scalar first, the rotation inertial ← frame). The HIL protocol v1
//                spelled the quaternion "orientation_wxyz"; ReadPoseJson still takes that name
//                from older clients, and a pose that gives both is refused.
//   intrinsics:  {"width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px",
//                 "distortion": {"k1", "k2", "k3", "p1", "p2"}, "pixel_centre", "K_opencv"}
//                (celestim's pixel-centre convention; K_opencv is the same camera with OpenCV's
//                centres at integers). Written in L1 records and post-processed labels.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/camera_model.h"
#include "core/frames.h"
#include "core/json_reader.h"

namespace celestim {

nlohmann::json Vector3ToJson(const Eigen::Vector3d& v);
nlohmann::json QuaternionToJson(const Eigen::Quaterniond& q);  // [w, x, y, z]

nlohmann::json PoseToJson(const Pose& pose);
// Reads a pose object; every other key is refused (ConfigError naming the file and field).
Pose ReadPoseJson(const JsonReader& node);

nlohmann::json CameraIntrinsicsToJson(const CameraModel& camera);
// Reads an intrinsics object as written above; "pixel_centre" and "K_opencv" are not read back
// (they restate the other fields). Throws ConfigError naming the field for a non-positive focal
// length or image size.
CameraModel ReadCameraIntrinsicsJson(const JsonReader& node);

}  // namespace celestim
