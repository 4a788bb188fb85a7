// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Plain records of a render job, as read from the Scene, Geometry and Body JSON files
// (docs/config.md) or from CORTO's files (core/corto_import.h). They hold no heavy data: meshes
// are loaded by LoadBodyMeshes once everything has been validated.

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/frames.h"
#include "core/procedural_body.h"

namespace celestim {

// ---- Body -----------------------------------------------------------------------------------

struct ShapeDesc {
  enum class Kind { kFile, kProcedural, kSphere };
  Kind kind = Kind::kProcedural;
  std::string file;                      // kFile: resolved path of an OBJ or PLY file
  double scale_to_m = 1.0;               // kFile: metres per mesh unit (1000 for a mesh in km)
  ProceduralAsteroidOptions procedural;  // kProcedural
  double sphere_radius_m = 1.0;          // kSphere: geodesic sphere, vertices on the sphere
  int sphere_frequency = 100;            // kSphere: 20·frequency² faces
};

// A reflectance model by name with its numeric parameters, checked against the models celestim
// knows (core/reflectance_catalog.h: KnownReflectanceModels).
struct ReflectanceDesc {
  std::string model = "lambert";
  std::map<std::string, double> parameters = {{"albedo", 0.1}};
  double Parameter(const std::string& name) const { return parameters.at(name); }
};

struct BodyDesc {
  std::string name = "body";
  ShapeDesc shape;
  ReflectanceDesc material;
  int pass_index = 1;             // instance id in labels; 0 is the background
  bool pass_index_given = false;  // set in the Body JSON (else a CORTO scene may set it)
  std::string source_file;        // the Body JSON it came from ("" when built in code)
};

// ---- Scene ----------------------------------------------------------------------------------

struct SunDesc {
  double irradiance_W_m2 = 1361.0;  // solar irradiance at the body, normal to the Sun direction
};

struct ImageDesc {
  int bit_depth = 16;  // 8 or 16 (PNG)
  // Radiance mapped to the largest digital number; nullopt: irradiance/π (a white Lambertian
  // surface lit at normal incidence is exactly full scale).
  std::optional<double> radiance_full_scale_W_m2_sr;
};

struct OutputsDesc {
  bool image_png = true;       // img/NNNNNN.png, bit_depth bits
  bool radiance_tiff = false;  // radiance/NNNNNN.tiff, float32 W m⁻² sr⁻¹
};

struct RenderSettings {
  bool shadows = true;  // trace shadow rays towards the Sun
};

struct SceneDesc {
  CameraModel camera = CameraModel::FromFieldOfView(1024, 1024, 0.1745329251994330);
  SunDesc sun;
  ImageDesc image;
  OutputsDesc outputs;
  RenderSettings render;
  std::string source_file;

  double RadianceFullScale() const {
    return image.radiance_full_scale_W_m2_sr.value_or(sun.irradiance_W_m2 / 3.14159265358979323846);
  }
};

// ---- Geometry -------------------------------------------------------------------------------

// Where the Sun is: a direction towards the Sun in the inertial frame (the same for every body),
// or a position (the direction is then taken from each body's centre).
struct SunGeometry {
  std::optional<Eigen::Vector3d> direction;  // unit vector towards the Sun
  std::optional<Eigen::Vector3d> position_m;
  Eigen::Vector3d DirectionFrom(const Eigen::Vector3d& point_m) const {
    return direction ? *direction : (*position_m - point_m).normalized();
  }
};

// One pose set: one image.
struct GeometrySample {
  Pose camera;
  std::vector<Pose> bodies;  // one per body, in the order the bodies are given
  SunGeometry sun;
};

struct GeometryDesc {
  std::vector<GeometrySample> samples;
  std::string source_file;
};

}  // namespace celestim
