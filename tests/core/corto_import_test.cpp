// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/corto_import.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/errors.h"
#include "core/json_reader.h"

namespace celestim {
namespace {

TEST(CortoImport, SceneFields) {
  const auto json = ParseJsonText(R"js({
    "camera_settings": {"fov": 10, "res_x": 1024, "res_y": 512, "film_exposure": 4, "sensor": "BW",
                        "K": "np.eye(3,dtype = float)", "clip_start": 0.1, "clip_end": 10000,
                        "bit_encoding": "8", "viewtransform": "Filmic"},
    "sun_settings": {"angle": 0.53, "energy": 7},
    "body_settings": {"pass_index": 1, "diffuse_bounces": 0},
    "rendering_settings": {
  "engine" : "CYCLES", "device" : "CPU", "samples" : 64
}
})js",
                                  "corto_scene.json");
  ASSERT_TRUE(IsCortoScene(json));
  const CortoScene corto = ImportCortoScene(json, "corto_scene.json");
  // FOV spans the larger side (1024 px).
  EXPECT_NEAR(corto.scene.camera.fx(), 512.0 / std::tan(5.0 * std::numbers::pi / 180), 1e-9);
  EXPECT_DOUBLE_EQ(corto.scene.camera.cx(), 512.0);
  EXPECT_DOUBLE_EQ(corto.scene.camera.cy(), 256.0);
  EXPECT_DOUBLE_EQ(*corto.scene.sun.irradiance_W_m2, 7.0);
  EXPECT_DOUBLE_EQ(corto.scene.RadianceFullScale(), 0.25);
  EXPECT_EQ(corto.scene.image.bit_depth, 8);
  ASSERT_EQ(corto.pass_indices.size(), 1u);
  EXPECT_EQ(corto.pass_indices[0], 1);
  // Filmic, Sun angle, bounces and three render settings are reported.
  EXPECT_EQ(corto.warnings.size(), 6u);
}

TEST(CortoImport, PortraitFovUsesHeight) {
  const auto json =
      ParseJsonText(R"({"camera_settings": {"fov": 20, "res_x": 300, "res_y": 600}})", "s.json");
  const CortoScene corto = ImportCortoScene(json, "s.json");
  EXPECT_NEAR(corto.scene.camera.fx(), 300.0 / std::tan(10.0 * std::numbers::pi / 180), 1e-9);
}

TEST(CortoImport, CameraAxesConverted) {
  // A Blender camera with identity orientation looks along world −Z with +Y up.
  const auto json = ParseJsonText(R"({
    "sun": {"position": [[0, 40000, 0], [10, 0, 0]]},
    "camera": {"position": [[0, 0, 10], [0, 0, 20]], "orientation": [[1, 0, 0, 0], [1, 0, 0, 0]]},
    "body": {"position": [[0, 0, 0], [0, 0, 0]], "orientation": [[1, 0, 0, 0], [0, 0, 0, 1]]}
  })",
                                  "g.json");
  ASSERT_TRUE(IsCortoGeometry(json));
  const GeometryDesc g = ImportCortoGeometry(json, "g.json", /*unit_m=*/1000.0);
  ASSERT_EQ(g.samples.size(), 2u);
  const Eigen::Matrix3d r = g.samples[0].camera.orientation.toRotationMatrix();
  EXPECT_NEAR(
      (r * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-15);  // boresight
  EXPECT_NEAR(
      (r * Eigen::Vector3d::UnitY() - Eigen::Vector3d(0, -1, 0)).norm(), 0, 1e-15);  // image down
  EXPECT_NEAR((r * Eigen::Vector3d::UnitX() - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-15);  // right
  EXPECT_DOUBLE_EQ(g.samples[1].camera.position_m.z(), 20000.0);
  EXPECT_NEAR((*g.samples[0].sun.direction - Eigen::Vector3d::UnitY()).norm(), 0, 1e-15);
  EXPECT_NEAR((*g.samples[1].sun.direction - Eigen::Vector3d::UnitX()).norm(), 0, 1e-15);
  EXPECT_NEAR(std::abs(g.samples[1].bodies[0].orientation.z()), 1.0, 1e-15);
}

TEST(CortoImport, GeometryErrorsNameField) {
  const auto mismatched = ParseJsonText(R"({
    "sun": {"position": [[0, 1, 0]]},
    "camera": {"position": [[0, 0, 10], [0, 0, 20]], "orientation": [[1, 0, 0, 0], [1, 0, 0, 0]]},
    "body": {"position": [[0, 0, 0], [0, 0, 0]]}})",
                                        "g.json");
  try {
    ImportCortoGeometry(mismatched, "g.json");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/sun");
  }
  const auto zero_quaternion = ParseJsonText(R"({
    "sun": {"position": [[0, 1, 0], [0, 1, 0]]},
    "camera": {"position": [[0, 0, 10], [0, 0, 20]], "orientation": [[1, 0, 0, 0], [0, 0, 0, 0]]},
    "body": {"position": [[0, 0, 0], [0, 0, 0]]}})",
                                             "g.json");
  try {
    ImportCortoGeometry(zero_quaternion, "g.json");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/camera/orientation/1");
    EXPECT_NE(std::string(e.what()).find("zero norm"), std::string::npos);
  }
}

}  // namespace
}  // namespace celestim
