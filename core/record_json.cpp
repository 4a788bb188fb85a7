// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/record_json.h"

#include <numbers>

namespace celestim {

nlohmann::json Vector3ToJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json QuaternionToJson(const Eigen::Quaterniond& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}

nlohmann::json PoseToJson(const Pose& pose) {
  nlohmann::json json = {{"position_m", Vector3ToJson(pose.position_m)},
                         {"orientation", QuaternionToJson(pose.orientation)}};
  // Rates only where a pose has them, so still scenes keep their files (and fingerprints).
  if (!pose.velocity_m_s.isZero(0)) json["velocity_m_s"] = Vector3ToJson(pose.velocity_m_s);
  if (!pose.angular_velocity_rad_s.isZero(0)) {
    json["angular_velocity_deg_s"] =
        Vector3ToJson(pose.angular_velocity_rad_s * (180.0 / std::numbers::pi));
  }
  return json;
}

Pose ReadPoseJson(const JsonReader& node) {
  Pose pose;
  pose.position_m = node.Child("position_m").AsVector3();
  const bool v1_spelling = node.Has("orientation_wxyz");
  if (v1_spelling && node.Has("orientation")) {
    node.FailMember("orientation_wxyz", "repeats \"orientation\": give one of them");
  }
  pose.orientation = node.Child(v1_spelling ? "orientation_wxyz" : "orientation").AsQuaternion();
  if (node.Has("velocity_m_s")) pose.velocity_m_s = node.Child("velocity_m_s").AsVector3();
  if (node.Has("angular_velocity_deg_s")) {
    pose.angular_velocity_rad_s =
        node.Child("angular_velocity_deg_s").AsVector3() * (std::numbers::pi / 180.0);
  }
  node.CheckAllKeysRead();
  return pose;
}

nlohmann::json CameraIntrinsicsToJson(const CameraModel& c) {
  const BrownConrady& d = c.distortion();
  return {
      {"width_px", c.width()},
      {"height_px", c.height()},
      {"fx_px", c.fx()},
      {"fy_px", c.fy()},
      {"cx_px", c.cx()},
      {"cy_px", c.cy()},
      {"distortion", {{"k1", d.k1}, {"k2", d.k2}, {"k3", d.k3}, {"p1", d.p1}, {"p2", d.p2}}},
      {"pixel_centre", "pixel (col, row) is centred at (col + 0.5, row + 0.5)"},
      {"K_opencv", {{c.fx(), 0.0, c.cx() - 0.5}, {0.0, c.fy(), c.cy() - 0.5}, {0.0, 0.0, 1.0}}}};
}

CameraModel ReadCameraIntrinsicsJson(const JsonReader& node) {
  BrownConrady d;
  if (const auto distortion = node.OptionalChild("distortion")) {
    d.k1 = distortion->NumberOr("k1", 0);
    d.k2 = distortion->NumberOr("k2", 0);
    d.k3 = distortion->NumberOr("k3", 0);
    d.p1 = distortion->NumberOr("p1", 0);
    d.p2 = distortion->NumberOr("p2", 0);
  }
  const double fx = node.Number("fx_px"), fy = node.Number("fy_px");
  if (!(fx > 0)) node.FailMember("fx_px", "must be > 0");
  if (!(fy > 0)) node.FailMember("fy_px", "must be > 0");
  const int width = node.Int("width_px"), height = node.Int("height_px");
  if (width < 1) node.FailMember("width_px", "must be ≥ 1");
  if (height < 1) node.FailMember("height_px", "must be ≥ 1");
  return CameraModel(width, height, fx, fy, node.Number("cx_px"), node.Number("cy_px"), d);
}

}  // namespace celestim
