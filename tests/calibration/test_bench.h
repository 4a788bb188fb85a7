// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The bench the calibration tests run on: TinyV3RSE's geometry at half resolution (720² screen
// of 88.2 µm behind a 180 mm collimator, 512² camera of 36 µm pixels behind 50.7 mm: 1.45
// screen pixels per camera pixel, ≈ 20° field) with every optical defect switched on.

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "calibration/calibration_file.h"
#include "calibration/geometric.h"
#include "calibration/photometric.h"
#include "mocks/mock_camera.h"
#include "mocks/mock_display.h"
#include "mocks/synthetic_optics.h"

namespace celestim::testing {

// What the test bench and the calibration benchmark share at any size: the collimator's
// distortion and defocus, a misalignment of the camera, and the EMVA sensor but its exposure
// (which depends on the pixel size). The screen and the camera are set by each bench.
inline SyntheticOpticsOptions BenchOpticsBase() {
  SyntheticOpticsOptions o;
  o.collimator.k1 = 0.005;
  o.collimator.defocus_sigma_px = 0.4;
  o.misalignment.tilt_x_rad = 0.3 * M_PI / 180;
  o.misalignment.tilt_y_rad = -0.2 * M_PI / 180;
  o.misalignment.roll_rad = 0.5 * M_PI / 180;
  o.misalignment.decentre_x_mm = 0.2;
  o.misalignment.decentre_y_mm = -0.1;
  o.sensor.input_unit = EmvaSensorOptions::InputUnit::kPhotons;
  o.sensor.quantum_efficiency = 0.6;
  o.sensor.gain_dn_per_e = 0.25;
  o.sensor.full_well_e = 20000;
  o.sensor.dark_offset_dn = 40;
  o.sensor.dark_noise_e = 5;
  o.sensor.prnu_percent = 0.5;
  o.sensor.dsnu_e = 2;
  return o;
}

// The camera lens' distortion on both benches.
inline BrownConrady BenchLensDistortion() {
  BrownConrady d;
  d.k1 = -0.08;
  d.k2 = 0.02;
  d.p1 = 2e-4;
  d.p2 = -1e-4;
  return d;
}

inline SyntheticOpticsOptions TestBench(bool noise) {
  SyntheticOpticsOptions o = BenchOpticsBase();
  o.screen.width_px = 720;
  o.screen.height_px = 720;
  o.screen.pixel_pitch_um = 88.2;
  o.collimator.focal_length_mm = 180;
  o.collimator.vignetting_cos_power = 4;
  o.pixel_size_um = 36;
  o.camera = CameraModel(512, 512, 50.7e3 / 36, 50.75e3 / 36, 259.3, 253.8, BenchLensDistortion());
  o.lens.f_number = 8;
  o.sensor.exposure_s = 0.5e-3;
  o.sensor.bit_depth = 12;
  o.sensor.camera_seed = 7;
  o.noise = noise;
  return o;
}

// A mock bench: display, camera through the optics, and the view setter for the stage.
struct MockBench {
  explicit MockBench(const SyntheticOpticsOptions& optics)
      : display(optics.screen), camera(display, optics) {
    camera.Start();
  }
  SetViewFunction ViewSetter() {
    return [this](int, const ViewAttitude& a) { camera.SetMount({a.pitch_rad, a.yaw_rad, 0}); };
  }
  BenchDevices Devices() const {
    return {"mock display",
            display.size(),
            display.bit_depth(),
            camera.info().id,
            camera.applied().roi.size()};
  }
  MockDisplay display;
  MockCamera camera;
};

inline GeometricOptions TestGeometricOptions(const SyntheticOpticsOptions& optics) {
  GeometricOptions g;
  g.collimator_focal_length_mm = optics.collimator.focal_length_mm;
  g.screen_pitch_um = optics.screen.pixel_pitch_um;
  g.progress = false;
  return g;
}

// A bench calibrated geometrically and photometrically, once per process (noise-free or with
// the EMVA noise), kept for the tests that use it afterwards.
struct CalibratedBench {
  std::unique_ptr<MockBench> bench;
  Calibration calibration;
};

// CTest runs each test in its own process: the calibration is kept on disk for the other
// processes of the same test binary (the folder is named after the binary's build time, so a
// rebuilt binary never sees an old calibration).
inline std::filesystem::path CalibrationCache(bool noise) {
  const auto built = std::filesystem::last_write_time("/proc/self/exe").time_since_epoch().count();
  return std::filesystem::temp_directory_path() /
         ("celestim_test_calibration_" + std::to_string(built) + (noise ? "_emva" : "_ideal"));
}

inline CalibratedBench& Calibrated(bool noise) {
  static CalibratedBench cache[2];
  CalibratedBench& c = cache[noise ? 1 : 0];
  if (c.bench) return c;
  const SyntheticOpticsOptions optics = TestBench(noise);
  c.bench = std::make_unique<MockBench>(optics);
  const std::filesystem::path folder = CalibrationCache(noise);
  if (std::filesystem::exists(folder / "calibration.json")) {
    c.calibration = LoadCalibrationFor(folder.string(), c.bench->Devices(), true);
    return c;
  }
  c.calibration.devices = c.bench->Devices();
  c.calibration.geometric = CalibrateGeometry(
      c.bench->display, c.bench->camera, TestGeometricOptions(optics), c.bench->ViewSetter());
  PhotometricOptions p;
  p.progress = false;
  p.frames_per_level = noise ? 4 : 1;
  c.calibration.photometric = CalibratePhotometry(c.bench->display, c.bench->camera, p);
  SaveCalibration(folder.string(), c.calibration);
  return c;
}

}  // namespace celestim::testing
