// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A small scene for the HIL tests: a 500 m sphere seen by a square camera along an approach
// trajectory, so that a run of hundreds of frames stays fast.

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/frames.h"
#include "core/render_job.h"

namespace celestim::testing {

// A smooth Lambertian sphere of 500 m (albedo 0.5, geodesic `sphere_frequency`) seen by
// `camera` in 8-bit images with their labels, without geometry: the HIL tests and the HIL
// benchmark each fly their own trajectory past it.
inline RenderJob SphereJob(const CameraModel& camera, int sphere_frequency) {
  RenderJob job;
  job.scene.camera = camera;
  job.scene.image.bit_depth = 8;
  job.scene.image.radiance_full_scale_W_m2_sr = 0.5 * 1361.0 / M_PI;
  job.scene.outputs.labels = {"l1"};
  BodyDesc body;
  body.name = "sphere";
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.sphere_radius_m = 500;
  body.shape.sphere_frequency = sphere_frequency;
  body.shape.smooth_normals = true;
  body.material.model = "lambert";
  body.material.parameters = {{"albedo", 0.5}};
  job.bodies.push_back(body);
  return job;
}

inline RenderJob ApproachJob(int size_px, std::size_t poses, double fov_deg = 20.0) {
  RenderJob job =
      SphereJob(CameraModel::FromFieldOfView(size_px, size_px, fov_deg * M_PI / 180.0), 24);
  for (std::size_t i = 0; i < poses; ++i) {
    const double t = poses > 1 ? static_cast<double>(i) / static_cast<double>(poses - 1) : 0.0;
    GeometrySample s;
    const double range_m = 9000.0 - 4500.0 * t;
    s.camera.position_m = {-range_m, 300.0 * std::sin(3 * t), 200.0 * t};
    // Aim a little beside the body so the image is not centred.
    const Eigen::Vector3d target(0, 150.0 * std::cos(2 * t), -100.0);
    s.camera.orientation = LookAt(s.camera.position_m, target, Eigen::Vector3d::UnitZ());
    Pose b;
    b.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * t, Eigen::Vector3d::UnitZ()));
    s.bodies.push_back(b);
    s.sun.direction = Eigen::Vector3d(-0.6, 0.7, 0.3).normalized();
    job.geometry.samples.push_back(s);
  }
  return job;
}

// The acceptance bench's synthetic optics: a 640² screen of 99.2 µm (TinyV3RSE's field at 1.45
// screen px per camera px) behind a 180 mm collimator, a 384² camera of 48 µm (the 1024 × 18 µm
// sensor's 18.4 mm side) behind 50.7 mm, every defect on, 12-bit EMVA sensor with noise.
inline constexpr int kBenchScreenPx = 640;
inline constexpr int kBenchCameraPx = 384;
inline constexpr double kBenchPixelUm = 48.0;

inline nlohmann::json DefectiveBenchOptics() {
  return {{"screen",
           {{"width_px", kBenchScreenPx}, {"height_px", kBenchScreenPx}, {"pixel_pitch_um", 99.2}}},
          {"collimator",
           {{"focal_length_mm", 180},
            {"k1", 0.004},
            {"defocus_sigma_px", 0.4},
            {"vignetting_cos_power", 4}}},
          {"misalignment",
           {{"tilt_x_deg", 0.2}, {"tilt_y_deg", -0.15}, {"roll_deg", 0.4}, {"decentre_x_mm", 0.1}}},
          {"camera",
           {{"width_px", kBenchCameraPx},
            {"height_px", kBenchCameraPx},
            {"pixel_size_um", kBenchPixelUm},
            {"focal_length_mm", 50.7},
            {"distortion", {{"k1", -0.06}, {"k2", 0.01}}}}},
          {"sensor",
           {{"exposure_s", 0.5e-3},
            {"gain_dn_per_e", 0.25},
            {"bit_depth", 12},
            {"dark_offset_dn", 40},
            {"dark_noise_e", 5},
            {"prnu_percent", 0.5},
            {"camera_seed", 7}}}};
}

// A fresh folder under the system's temporary directory, removed at destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("celestim-hil-" + name + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string str() const { return path_.string(); }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace celestim::testing
