// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/corto_import.h"

#include <cmath>
#include <numbers>

#include "core/errors.h"
#include "core/json_reader.h"

namespace celestim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// CORTO writes some numbers as strings (bit_encoding '8' / '16').
int IntOrIntString(const JsonReader& reader) {
  if (reader.value().is_string()) {
    const std::string text = reader.AsString();
    try {
      std::size_t used = 0;
      const int value = std::stoi(text, &used);
      if (used == text.size()) return value;
    } catch (const std::exception&) {
    }
    reader.Fail("expected an integer");
  }
  return reader.AsInt();
}

void ImportCamera(const JsonReader& camera, CortoScene& out) {
  const int width = camera.Int("res_x");
  const int height = camera.Int("res_y");
  if (width < 1 || height < 1) camera.Fail("res_x and res_y must be positive");
  const JsonReader fov = camera.Child("fov");
  const double fov_deg = fov.AsFiniteNumber();
  if (!(fov_deg > 0 && fov_deg < 180)) fov.Fail("field of view must be in (0, 180) degrees");
  // Sensor fit AUTO: the angle spans the larger image side.
  out.scene.camera = CameraModel::FromFieldOfView(width,
                                                  height,
                                                  fov_deg * kDegToRad,
                                                  /*fov_across_height=*/height > width);
  if (camera.Has("film_exposure")) {
    const double exposure = camera.Number("film_exposure");
    if (!(exposure > 0)) camera.FailMember("film_exposure", "must be positive");
    out.scene.image.radiance_full_scale_W_m2_sr = 1.0 / exposure;
  } else {
    out.scene.image.radiance_full_scale_W_m2_sr = 1.0;
  }
  if (auto bits = camera.OptionalChild("bit_encoding")) {
    out.scene.image.bit_depth = IntOrIntString(*bits);
    if (out.scene.image.bit_depth != 8 && out.scene.image.bit_depth != 16) {
      bits->Fail("must be 8 or 16");
    }
  }
  if (camera.Has("viewtransform")) {
    const std::string view = camera.String("viewtransform");
    if (view != "Standard" && view != "Raw") {
      out.warnings.push_back(camera.ChildPath("viewtransform") + " = " + view +
                             ": celestim images are linear in radiance (as 'Raw'); no tone map");
    }
  }
  if (camera.Has("sensor") && camera.String("sensor") != "BW") {
    out.warnings.push_back(camera.ChildPath("sensor") + ": celestim renders grayscale images");
  }
  for (const char* unused : {"K", "clip_start", "clip_end"}) camera.Ignore(unused);
  camera.CheckAllKeysRead();
}

void ImportSun(const JsonReader& sun, CortoScene& out) {
  if (sun.Has("energy")) {
    const double energy = sun.Number("energy");
    if (!(energy > 0)) sun.FailMember("energy", "must be positive");
    out.scene.sun.irradiance_W_m2 = energy;
  }
  if (sun.Has("angle") && sun.Number("angle") > 0) {
    out.warnings.push_back(sun.ChildPath("angle") +
                           ": the Sun is rendered as a point source (no penumbra)");
  }
  sun.CheckAllKeysRead();
}

void ImportBody(const JsonReader& body, CortoScene& out) {
  out.pass_indices.push_back(body.IntOr("pass_index", 0));
  for (const auto& [key, value] : body.value().items()) {
    (void)value;
    if (key.ends_with("bounces")) {
      body.Ignore(key);
      out.warnings.push_back(body.ChildPath(key) + ": bounce limits do not apply (direct light)");
    }
  }
  body.CheckAllKeysRead();
}

// A CORTO geometry array: N×k, or a single k-vector meaning N = 1.
std::vector<std::vector<double>> ReadRows(const JsonReader& array, std::size_t width) {
  std::vector<std::vector<double>> rows;
  if (array.ArraySize() > 0 && !array.Element(0).value().is_array()) {
    rows.push_back(array.AsNumbers(width));
    return rows;
  }
  for (std::size_t i = 0; i < array.ArraySize(); ++i)
    rows.push_back(array.Element(i).AsNumbers(width));
  if (rows.empty()) array.Fail("no samples");
  return rows;
}

Eigen::Quaterniond RowQuaternion(const JsonReader& array,
                                 std::size_t index,
                                 const std::vector<double>& q) {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  // CORTO's own check: relative tolerance 1e-4 on the norm.
  if (!(norm > 0) || std::abs(norm - 1.0) > 1e-4) {
    const JsonReader element = array.value()[0].is_array() ? array.Element(index) : array;
    element.Fail(norm > 0 ? "quaternion [w, x, y, z] must have unit norm"
                          : "quaternion [w, x, y, z] has zero norm");
  }
  return Eigen::Quaterniond(q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm);
}

struct PoseRows {
  std::vector<std::vector<double>> positions, orientations;
  JsonReader orientation_reader;
};

PoseRows ReadPoseRows(const JsonReader& entity, bool orientation_required) {
  PoseRows rows{ReadRows(entity.Child("position"), 3), {}, entity};
  if (orientation_required || entity.Has("orientation")) {
    rows.orientation_reader = entity.Child("orientation");
    rows.orientations = ReadRows(rows.orientation_reader, 4);
    if (rows.orientations.size() != rows.positions.size()) {
      rows.orientation_reader.Fail("has " + std::to_string(rows.orientations.size()) +
                                   " samples but position has " +
                                   std::to_string(rows.positions.size()));
    }
  }
  entity.CheckAllKeysRead();
  return rows;
}

Pose RowPose(const PoseRows& rows, std::size_t i, double unit_m) {
  Pose pose;
  pose.position_m =
      Eigen::Vector3d(rows.positions[i][0], rows.positions[i][1], rows.positions[i][2]) * unit_m;
  if (!rows.orientations.empty()) {
    pose.orientation = RowQuaternion(rows.orientation_reader, i, rows.orientations[i]);
  }
  return pose;
}

}  // namespace

Eigen::Quaterniond CelestimCameraFromCortoCamera() {
  // R_cv = R_blender · diag(1, −1, −1): a half turn about X.
  return Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0);
}

bool IsCortoScene(const nlohmann::json& json) {
  return json.is_object() && json.contains("camera_settings");
}

bool IsCortoGeometry(const nlohmann::json& json) {
  return json.is_object() && !json.contains("samples") && json.contains("camera") &&
         json["camera"].is_object() && json["camera"].contains("position");
}

CortoScene ImportCortoScene(const nlohmann::json& json, const std::string& file) {
  const JsonReader root(json, file);
  CortoScene out;
  out.scene.source_file = file;
  ImportCamera(root.Child("camera_settings"), out);
  if (auto sun = root.OptionalChild("sun_settings")) ImportSun(*sun, out);
  if (auto body = root.OptionalChild("body_settings")) ImportBody(*body, out);
  for (int n = 1; root.Has("body_settings_" + std::to_string(n)); ++n) {
    ImportBody(root.Child("body_settings_" + std::to_string(n)), out);
  }
  if (auto rendering = root.OptionalChild("rendering_settings")) {
    for (const auto& [key, value] : rendering->value().items()) {
      rendering->Ignore(key);
      out.warnings.push_back(rendering->ChildPath(key) + " = " + JsonValueText(value) +
                             ": Blender render settings do not apply");
    }
  }
  root.CheckAllKeysRead();
  return out;
}

GeometryDesc ImportCortoGeometry(const nlohmann::json& json,
                                 const std::string& file,
                                 double unit_m) {
  if (!(unit_m > 0) || !std::isfinite(unit_m)) {
    throw InputError(file + ": CORTO unit (metres per Blender unit) must be positive");
  }
  const JsonReader root(json, file);
  const PoseRows camera = ReadPoseRows(root.Child("camera"), /*orientation_required=*/true);
  const std::size_t n = camera.positions.size();
  const JsonReader sun_reader = root.Child("sun");
  const PoseRows sun = ReadPoseRows(sun_reader, /*orientation_required=*/false);
  std::vector<PoseRows> bodies;
  std::vector<std::string> body_keys;
  if (root.Has("body")) body_keys.push_back("body");
  for (int k = 1; root.Has("body_" + std::to_string(k)); ++k)
    body_keys.push_back("body_" + std::to_string(k));
  if (body_keys.empty()) root.Fail("missing body (or body_1 … body_N)");
  for (const std::string& key : body_keys) {
    bodies.push_back(ReadPoseRows(root.Child(key), /*orientation_required=*/false));
  }
  auto check_count = [&](const PoseRows& rows, const std::string& key) {
    if (rows.positions.size() != n) {
      root.FailMember(key,
                      "has " + std::to_string(rows.positions.size()) + " samples but camera has " +
                          std::to_string(n));
    }
  };
  check_count(sun, "sun");
  for (std::size_t b = 0; b < bodies.size(); ++b) check_count(bodies[b], body_keys[b]);
  root.CheckAllKeysRead();

  GeometryDesc geometry;
  geometry.source_file = file;
  const Eigen::Quaterniond celestim_from_corto = CelestimCameraFromCortoCamera();
  for (std::size_t i = 0; i < n; ++i) {
    GeometrySample sample;
    sample.camera = RowPose(camera, i, unit_m);
    sample.camera.orientation = (sample.camera.orientation * celestim_from_corto).normalized();
    for (const PoseRows& body : bodies) sample.bodies.push_back(RowPose(body, i, unit_m));
    const Eigen::Vector3d sun_position(
        sun.positions[i][0], sun.positions[i][1], sun.positions[i][2]);
    if (!(sun_position.norm() > 0)) {
      sun_reader.FailMember(
          "position", "Sun at the origin gives no direction (sample " + std::to_string(i) + ")");
    }
    sample.sun.direction = sun_position.normalized();
    geometry.samples.push_back(std::move(sample));
  }
  return geometry;
}

}  // namespace celestim
