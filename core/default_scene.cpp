// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/default_scene.h"

#include <memory>
#include <numbers>

#include "core/model_config.h"

namespace celestim {
namespace {

// A 1 km asteroid (semi-axes 500 × 425 × 350 m, 200 000 faces, seed 42): fractal roughness,
// 300 craters and 1500 boulders of 6–40 m, i.e. boulders of 4–27 pixels in the demo image.
ModelConfig DemoModel() {
  ModelConfig model;
  model.seed = 42;
  model.base.semi_axes_m = {500.0, 425.0, 350.0};
  model.target_faces = 200000;
  model.roughness = FractalOctaves(/*largest_wavelength_m=*/400.0,
                                   /*amplitude_m=*/18.0,
                                   /*octaves=*/6,
                                   /*hurst=*/0.9);
  CraterModel craters;
  craters.sfd = {300, 15.0, 250.0, 2.0};
  model.craters = craters;
  BoulderModel boulders;
  boulders.sfd = {1500, 6.0, 40.0, 3.0};
  boulders.prominent_diameter_m = 15.0;
  // Itokawa-like axis ratios (~0.7, ~0.5) and deep fracture planes: blocks, not pebbles.
  boulders.rock_irregularity = 0.5;
  model.boulders = boulders;
  return model;
}

}  // namespace

RenderJob MakeDemoJob() {
  RenderJob job;
  job.scene.camera =
      CameraModel::FromFieldOfView(1024, 1024, /*fov_rad=*/28.0 * std::numbers::pi / 180.0);
  job.scene.sun.irradiance_W_m2 = 1361.0;
  job.scene.image.bit_depth = 16;
  // A dark (albedo 0.15) body: full scale at the radiance of a Lambertian surface of albedo 0.2
  // at normal incidence, so that even a slope facing the Sun stays below saturation.
  job.scene.image.radiance_full_scale_W_m2_sr = 0.2 * 1361.0 / std::numbers::pi;

  BodyDesc body;
  body.name = "demo-asteroid";
  body.shape.kind = ShapeDesc::Kind::kGenerated;
  body.shape.model = std::make_shared<const ModelConfig>(DemoModel());
  body.material.model = "lambert";
  body.material.parameters = {{"albedo", 0.15}};
  body.pass_index = 1;
  job.bodies.push_back(body);

  GeometrySample sample;
  sample.bodies.push_back(Pose{});  // at the origin, body frame = inertial frame
  sample.camera.position_m = {0.0, -3000.0, 0.0};
  sample.camera.orientation = LookAt(sample.camera.position_m,
                                     Eigen::Vector3d::Zero(),
                                     /*up=*/Eigen::Vector3d::UnitZ());
  // Towards the Sun: image left (−X), towards the camera (−Y), image up (+Z).
  sample.sun.direction = Eigen::Vector3d(-0.6, -0.55, 0.58).normalized();
  job.geometry.samples.push_back(sample);
  job.geometry.source_file = "(embedded demo)";
  job.scene.source_file = "(embedded demo)";
  return job;
}

}  // namespace celestim
