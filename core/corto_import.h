// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Importer for CORTO's scene and geometry JSON (see docs/config.md, "CORTO files").
//
// What is converted:
// * Cameras: CORTO (Blender) cameras look along −Z with +Y up; celestim's look along +Z with +Y
//   down, so q_celestim = q_corto ⊗ (0, 1, 0, 0) (a half turn about the camera's X axis).
// * camera.fov is the full field of view in degrees across the LARGER image side (Blender's
//   sensor fit AUTO); the principal point is the image centre and there is no distortion
//   (CORTO never uses camera.K).
// * sun.energy (Blender Sun strength, an irradiance) becomes the solar irradiance;
//   camera.film_exposure (a linear multiplier, full scale at 1) becomes
//   radiance_full_scale = 1 / film_exposure.
// * sun.position: only its direction from the world origin lights the scene (a Blender Sun lamp is
//   aimed at the origin), so it becomes a Sun direction.
// * Lengths are Blender units; `unit_m` gives metres per unit.
// Settings celestim does not reproduce (non-linear view transforms, RGB sensors, the Sun's angular
// size, Cycles sample and bounce counts) are reported in `warnings`, never silently dropped.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/scene_description.h"

namespace celestim {

// True for a JSON object shaped like a CORTO scene (has "camera_settings").
bool IsCortoScene(const nlohmann::json& json);
// True for a JSON object shaped like a CORTO geometry file (camera.position without "samples").
bool IsCortoGeometry(const nlohmann::json& json);

struct CortoScene {
  SceneDesc scene;
  std::vector<int> pass_indices;  // body_settings(_N).pass_index, in body order (may be empty)
  std::vector<std::string> warnings;
};

CortoScene ImportCortoScene(const nlohmann::json& json, const std::string& file);
GeometryDesc ImportCortoGeometry(const nlohmann::json& json,
                                 const std::string& file,
                                 double unit_m = 1.0);

// The rotation taking CORTO (Blender) camera axes to celestim (OpenCV) camera axes.
Eigen::Quaterniond CelestimCameraFromCortoCamera();

}  // namespace celestim
