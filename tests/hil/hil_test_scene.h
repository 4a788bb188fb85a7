// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A small scene for the HIL tests: a 500 m sphere seen by a square camera along an approach
// trajectory, so that a run of hundreds of frames stays fast.

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <string>

#include "core/frames.h"
#include "core/render_job.h"

namespace celestim::testing {

inline RenderJob ApproachJob(int size_px, std::size_t poses, double fov_deg = 20.0) {
  RenderJob job;
  job.scene.camera = CameraModel::FromFieldOfView(size_px, size_px, fov_deg * M_PI / 180.0);
  job.scene.image.bit_depth = 8;
  job.scene.image.radiance_full_scale_W_m2_sr = 0.5 * 1361.0 / M_PI;
  job.scene.outputs.labels = {"l1"};
  BodyDesc body;
  body.name = "sphere";
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.sphere_radius_m = 500;
  body.shape.sphere_frequency = 24;
  body.shape.smooth_normals = true;
  body.material.model = "lambert";
  body.material.parameters = {{"albedo", 0.5}};
  job.bodies.push_back(body);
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
