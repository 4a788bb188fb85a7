// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mocks/synthetic_optics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "core/errors.h"
#include "mocks/mock_display.h"

namespace celestim {
namespace {

SyntheticOpticsOptions Ideal() {
  SyntheticOpticsOptions o;
  o.screen.width_px = 720;
  o.screen.height_px = 720;
  o.screen.pixel_pitch_um = 88.2;
  o.pixel_size_um = 36;
  o.camera = CameraModel::FromFocalLength(512, 512, 50.7e-3, 36e-6);
  o.collimator.vignetting_cos_power = 0;
  o.sensor.input_unit = EmvaSensorOptions::InputUnit::kPhotons;
  o.noise = false;
  return o;
}

SyntheticOpticsOptions Everything() {
  SyntheticOpticsOptions o = Ideal();
  o.collimator.k1 = 0.01;
  o.collimator.k2 = -0.02;
  o.misalignment.tilt_x_rad = 0.004;
  o.misalignment.tilt_y_rad = -0.003;
  o.misalignment.roll_rad = 0.01;
  o.misalignment.decentre_x_mm = 0.3;
  o.misalignment.decentre_y_mm = -0.2;
  BrownConrady d;
  d.k1 = -0.1;
  d.k2 = 0.03;
  d.p1 = 3e-4;
  d.p2 = -2e-4;
  o.camera = CameraModel(512, 512, 1408, 1410, 258.2, 254.9, d);
  return o;
}

// With an ideal collimator and a pinhole camera, screen → camera is H = K_cam · R · K_scr⁻¹
// (reference/hil-bench.md), K_scr having the focal length f_c / pitch at the screen centre.
TEST(SyntheticOptics, IdealBenchIsTheRotationHomography) {
  SyntheticOpticsOptions o = Ideal();
  o.misalignment.tilt_x_rad = 0.01;
  o.misalignment.tilt_y_rad = -0.02;
  o.misalignment.roll_rad = 0.05;
  const SyntheticOptics optics(o);
  const double f_screen = 180e3 / 88.2;
  Eigen::Matrix3d k_screen, k_camera;
  k_screen << f_screen, 0, 360, 0, f_screen, 360, 0, 0, 1;
  const CameraModel& c = o.camera;
  k_camera << c.fx(), 0, c.cx(), 0, c.fy(), c.cy(), 0, 0, 1;
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.02, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Matrix3d h = k_camera * r * k_screen.inverse();
  for (const Eigen::Vector2d& s : {Eigen::Vector2d(0.5, 0.5),
                                   Eigen::Vector2d(360, 360),
                                   Eigen::Vector2d(719.5, 100.25),
                                   Eigen::Vector2d(33, 650)}) {
    const Eigen::Vector3d expected = h * s.homogeneous();
    const auto got = optics.ScreenToCamera(s);
    ASSERT_TRUE(got);
    EXPECT_NEAR((*got - expected.hnormalized()).norm(), 0, 1e-8) << s.transpose();
  }
  // TinyV3RSE at half resolution: 1.45 screen pixels per camera pixel.
  EXPECT_NEAR(optics.ScreenPixelsPerCameraPixel(), (36 / 50.7) / (88.2 / 180.0), 2e-3);
}

TEST(SyntheticOptics, CameraToScreenInvertsScreenToCamera) {
  const SyntheticOptics optics(Everything());
  double worst = 0;
  for (double y = 10; y < 720; y += 50) {
    for (double x = 10; x < 720; x += 50) {
      const auto u = optics.ScreenToCamera({x, y});
      ASSERT_TRUE(u);
      worst = std::max(worst, (optics.CameraToScreen(*u) - Eigen::Vector2d(x, y)).norm());
    }
  }
  EXPECT_LT(worst, 1e-8);
  // The decentre moves the collimator axis: its screen point looks along the camera's axis
  // rotated by the misalignment only.
  const Eigen::Vector2d axis(360 + 0.3 / 0.0882, 360 - 0.2 / 0.0882);
  const Eigen::Vector3d d = optics.ScreenDirection(axis);
  EXPECT_NEAR(d.x(), 0, 1e-12);
  EXPECT_NEAR(d.y(), 0, 1e-12);
}

// A uniform screen: photons = L · T π / (4 N²) · A · t · λ / (h c) · cos⁴θ.
TEST(SyntheticOptics, UniformScreenGivesTheRadiometricPhotonCount) {
  SyntheticOpticsOptions o = Everything();
  o.collimator.vignetting_cos_power = 4;
  const SyntheticOptics optics(o);
  MockDisplayOptions screen = o.screen;
  screen.presentation.background_level = 1.0;
  const MockDisplay display(screen);
  const double radiance = display.PixelRadiance(255);
  const double exposure_s = 2e-3;
  const cv::Mat photons = optics.Photons(display.radiance(), 1, exposure_s);
  const double photon_energy = 6.62607015e-34 * 299792458.0 / 550e-9;
  const double per_radiance =
      0.9 * std::numbers::pi / (4 * 64) * std::pow(36e-6, 2) * exposure_s / photon_energy;
  for (const cv::Point p : {cv::Point(256, 256), cv::Point(100, 400), cv::Point(60, 60)}) {
    const Eigen::Vector3d d = Eigen::Matrix3d(o.misalignment.Rotation()).transpose() *
                              o.camera.Unproject({p.x + 0.5, p.y + 0.5});
    const double cos4 = std::pow(d.z() / d.norm(), 4);
    EXPECT_NEAR(photons.at<float>(p) / (radiance * per_radiance * cos4), 1.0, 1e-4) << p;
  }
}

// Position of a vertical black/white edge (screen x = 361) along camera row 256, by the area
// method: over [a, b) the normalised profile p sums to b − e for a step at e blurred by any
// symmetric kernel.
double ImagedEdge(const SyntheticOptics& optics, const MockDisplayOptions& screen) {
  MockDisplay display(screen);
  cv::Mat image(screen.height_px, screen.width_px, CV_8UC1, cv::Scalar(0));
  image.colRange(361, screen.width_px).setTo(255);
  display.Show(image, 1);
  const cv::Mat photons = optics.Photons(display.radiance(), 1, 1e-3);
  const int row = 256, a = 220, b = 290;
  const double black = photons.at<float>(row, 100), white = photons.at<float>(row, 400);
  double sum = 0;
  for (int c = a; c < b; ++c) sum += (photons.at<float>(row, c) - black) / (white - black);
  return b - sum;
}

// Where the truth puts it: CameraToScreen(u, 256.5).x = 361, by Newton's method.
double TrueEdge(const SyntheticOptics& optics) {
  double u = 250;
  for (int i = 0; i < 50; ++i) {
    const double f = optics.CameraToScreen({u, 256.5}).x() - 361;
    const double df = (optics.CameraToScreen({u + 1e-4, 256.5}).x() - 361 - f) / 1e-4;
    u -= f / df;
  }
  return u;
}

// The camera images a screen edge where the truth maps it. The area integration is a box of the
// camera pixel's footprint on the screen, then a bilinear sample: with a sharp PSF the bilinear
// step aliases by a few hundredths of a pixel; with a wider PSF it vanishes.
TEST(SyntheticOptics, AnEdgeIsImagedWhereTheTruthMapsIt) {
  SyntheticOpticsOptions o = Everything();
  o.collimator.defocus_sigma_px = 0.3;
  const SyntheticOptics sharp(o);
  EXPECT_NEAR(ImagedEdge(sharp, o.screen), TrueEdge(sharp), 0.05);
  o.collimator.defocus_sigma_px = 1.0;
  const SyntheticOptics soft(o);
  EXPECT_NEAR(ImagedEdge(soft, o.screen), TrueEdge(soft), 0.01);
}

TEST(SyntheticOptics, ReadsTheBenchJson) {
  const SyntheticOpticsOptions o = ParseSyntheticOptics(R"({
    "screen": {"width_px": 640, "height_px": 480, "pixel_pitch_um": 50, "gamma": 2.4},
    "collimator": {"focal_length_mm": 200, "k1": 0.01, "defocus_sigma_px": 0.5},
    "misalignment": {"tilt_x_deg": 0.5, "roll_deg": -1, "decentre_x_mm": 0.1},
    "camera": {"width_px": 320, "height_px": 240, "focal_length_mm": 25, "pixel_size_um": 5,
               "principal_point_px": [161, 119], "distortion": {"k1": -0.1}, "serial": "s1"},
    "lens": {"f_number": 4},
    "sensor": {"exposure_s": 0.002, "bit_depth": 10, "noise": false}
  })",
                                                        "bench.json");
  EXPECT_EQ(o.screen.width_px, 640);
  EXPECT_DOUBLE_EQ(o.screen.gamma, 2.4);
  EXPECT_DOUBLE_EQ(o.collimator.focal_length_mm, 200);
  EXPECT_NEAR(o.misalignment.tilt_x_rad, 0.5 * std::numbers::pi / 180, 1e-15);
  EXPECT_NEAR(o.misalignment.roll_rad, -std::numbers::pi / 180, 1e-15);
  EXPECT_DOUBLE_EQ(o.camera.fx(), 5000);  // 25 mm / 5 µm
  EXPECT_DOUBLE_EQ(o.camera.cx(), 161);
  EXPECT_DOUBLE_EQ(o.camera.distortion().k1, -0.1);
  EXPECT_EQ(o.camera_serial, "s1");
  EXPECT_EQ(o.sensor.bit_depth, 10);
  EXPECT_FALSE(o.noise);
  try {
    ParseSyntheticOptics(R"({"collimator": {"focal_lenght_mm": 200}})", "bench.json");
    ADD_FAILURE() << "a misspelt key was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/collimator/focal_lenght_mm");
  }
  EXPECT_THROW(ParseSyntheticOptics(R"({"collimator": {"focal_length_mm": -1}})", "b.json"),
               InputError);
}

}  // namespace
}  // namespace celestim
