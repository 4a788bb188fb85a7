// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/default_scene.h"

#include <memory>
#include <numbers>

#include "core/model_config.h"
#include "core/spectral.h"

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

RenderJob MakeStarTrackerDemoJob() {
  RenderJob job = MakeDemoJob();
  SceneDesc& scene = job.scene;
  scene.camera =
      CameraModel::FromFieldOfView(1024, 1024, /*fov_rad=*/20.0 * std::numbers::pi / 180.0);
  scene.sun.irradiance_W_m2.reset();  // 1 au, in the band
  scene.image.radiance_full_scale_W_m2_sr.reset();
  SensorDesc sensor;
  sensor.aperture_diameter_m = 0.02;
  sensor.exposure_s = 0.1;
  sensor.transmission = 0.8;
  sensor.quantum_efficiency = 0.6;
  sensor.full_well_e = 5000;  // a V 4 star fills a pixel; fainter ones stay in range
  sensor.band = BandDesc{};
  sensor.band->min_nm = 400;
  sensor.band->max_nm = 700;
  sensor.band_radiometry = std::make_shared<const BandRadiometry>(
      ComputeBandRadiometry(*sensor.band,
                            ReadSolarSpectrum(sensor.band->solar_spectrum_file),
                            sensor.quantum_efficiency));
  scene.sensor = sensor;
  StarsDesc stars;
  stars.magnitude_limit = 7.0;
  stars.epoch_julian_year = 2027.0;
  scene.stars = stars;
  scene.outputs.labels = {"l1"};
  scene.source_file = "(embedded star-tracker demo)";

  // Boresight towards Orion's belt (RA 84°, Dec −1.5°, ICRS = the inertial frame); the asteroid
  // 100 km ahead, 3° off the boresight, lit from 60° aside.
  const double deg = std::numbers::pi / 180.0;
  const auto direction = [&](double ra_deg, double dec_deg) {
    return Eigen::Vector3d(std::cos(dec_deg * deg) * std::cos(ra_deg * deg),
                           std::cos(dec_deg * deg) * std::sin(ra_deg * deg),
                           std::sin(dec_deg * deg));
  };
  GeometrySample& sample = job.geometry.samples.at(0);
  const Eigen::Vector3d boresight = direction(84.0, -1.5);
  sample.camera.position_m = -1e5 * direction(81.0, -1.5);
  sample.camera.orientation = LookAt(
      sample.camera.position_m, sample.camera.position_m + boresight, Eigen::Vector3d::UnitZ());
  sample.sun.direction = direction(81.0 + 120.0, 20.0);
  job.geometry.source_file = "(embedded star-tracker demo)";
  return job;
}

}  // namespace celestim
