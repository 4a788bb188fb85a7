// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Synthetic optics of the bench: what the camera sensor receives when the mock display shows an
// image behind the collimator (docs/calibration.md has the JSON format and the units).
//
// Chain for a camera pixel centre u (camera pixels, centres at +0.5):
//   d_cam   = camera.Unproject(u)                       camera lens: K + Brown–Conrady
//   d_coll  = R_misᵀ · R_mountᵀ · d_cam                  misalignment (tilt x, tilt y, roll) and
//                                                        the camera mount's attitude
//   x_d     = d_coll.xy / d_coll.z                       tangent of the field angle
//   x_n     = x_d / (1 + kc1 r² + kc2 r⁴) (inverted)     collimator radial distortion, r = |x_n|
//   p_mm    = f_c · x_n + decentre_mm                     point of the collimator's focal plane
//   s       = p_mm / pitch + screen centre               screen pixels (centres at +0.5)
// so screen → camera is the exact inverse (ScreenToCamera), the "ground truth" of calibration.
// With no distortion, misalignment decentre or mount rotation it is the homography
// H = K_cam · R · K_scr⁻¹ with K_scr's focal length f_c / pitch (reference/hil-bench.md).
//
// Radiometry: the camera receives the screen radiance L through a lens of f-number N and
// transmission T, as photons per pixel per exposure:
//   photons = L · T · π / (4 N²) · vignetting · A_pixel · t_exp · λ / (h c)
// with vignetting = cos(θ)^cos_power of the field angle θ in the collimator. Area integration
// over the camera pixel and the defocus PSF are one separable filter on the radiance screen:
// a box of the camera pixel's footprint on the screen convolved with a Gaussian of
// defocus_sigma_px (screen pixels), then an exact bilinear sample at the footprint's centre
// (cv::remap is not used: it rounds positions to 1/32 pixel). The sensor is the EMVA 1288 model
// of noise/sensor_model.h; without noise the mean electrons are scaled and rounded.
//
// All maps are computed once per (optics, mount attitude, radiance screen size); a frame is
// one filter, one bilinear resampling and the sensor.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "core/camera_model.h"
#include "mocks/mock_display.h"
#include "noise/sensor_model.h"

namespace celestim {

struct CollimatorOptions {
  double focal_length_mm = 180.0;
  double k1 = 0, k2 = 0;              // radial distortion of the tangent-plane coordinates
  double defocus_sigma_px = 0.3;      // Gaussian PSF on the screen, screen pixels (0: none)
  double vignetting_cos_power = 4.0;  // gain cos(θ)^power of the field angle (0: none)
};

// Screen relative to camera: rotations in radians (JSON in degrees), decentre of the collimator
// axis on the screen in mm (the axis meets the screen at centre + decentre / pitch).
struct MisalignmentOptions {
  double tilt_x_rad = 0;  // about the camera's +X (pitch)
  double tilt_y_rad = 0;  // about +Y (yaw)
  double roll_rad = 0;    // about +Z (boresight)
  double decentre_x_mm = 0;
  double decentre_y_mm = 0;
  // R = Rz(roll) · Ry(tilt_y) · Rx(tilt_x): camera frame from collimator frame.
  Eigen::Matrix3d Rotation() const;
};

struct LensRadiometry {
  double f_number = 8.0;
  double transmission = 0.9;   // (0, 1]
  double wavelength_nm = 550;  // mean wavelength for the photon energy
};

struct SyntheticOpticsOptions {
  MockDisplayOptions screen;  // the mock display's screen and emission model
  CollimatorOptions collimator;
  MisalignmentOptions misalignment;
  CameraModel camera = CameraModel::FromFocalLength(1024, 1024, 50.7e-3, 18e-6);
  double pixel_size_um = 18.0;
  LensRadiometry lens;
  // Input in photons (quantum_efficiency applies); exposure_s is the exposure time.
  EmvaSensorOptions sensor;
  bool noise = true;  // false: mean signal, rounded (no shot, read or pattern noise)
  std::string camera_serial = "mock-0001";

  void Check() const;  // throws InputError naming the field
};

// Parses the bench JSON (docs/calibration.md). Unknown fields are ConfigErrors.
SyntheticOpticsOptions LoadSyntheticOptics(const std::string& path);
SyntheticOpticsOptions ParseSyntheticOptics(const std::string& json_text,
                                            const std::string& source_name);

// Camera mount attitude (the bench's pitch / yaw stage), radians, applied after misalignment.
struct MountAttitude {
  double pitch_rad = 0;  // about camera +X
  double yaw_rad = 0;    // about camera +Y
  double roll_rad = 0;   // about +Z
  Eigen::Matrix3d Rotation() const;
};

class SyntheticOptics {
 public:
  explicit SyntheticOptics(const SyntheticOpticsOptions& options);

  const SyntheticOpticsOptions& options() const { return options_; }
  const CameraModel& camera() const { return options_.camera; }
  void SetMount(const MountAttitude& mount);
  const MountAttitude& mount() const { return mount_; }

  // Ground truth. Camera pixel of a screen point (nullopt when it leaves the camera's
  // hemisphere), and the screen point a camera pixel sees.
  std::optional<Eigen::Vector2d> ScreenToCamera(const Eigen::Vector2d& screen_px) const;
  Eigen::Vector2d CameraToScreen(const Eigen::Vector2d& camera_px) const;
  // Direction in the collimator frame of a screen point, and back.
  Eigen::Vector3d ScreenDirection(const Eigen::Vector2d& screen_px) const;
  // Screen pixels per camera pixel at the image centre (geometric mean of both axes).
  double ScreenPixelsPerCameraPixel() const;

  // Mean photons per camera pixel (CV_32FC1, camera size) for a radiance screen of the mock
  // display (W m⁻² sr⁻¹, `oversampling` samples per screen pixel) and an exposure time.
  cv::Mat Photons(const cv::Mat& radiance, int oversampling, double exposure_s) const;
  // Photons per (W m⁻² sr⁻¹) of uniform radiance at a camera pixel, without vignetting.
  double PhotonsPerRadiance(double exposure_s) const;
  // Vignetting gain of each camera pixel (CV_32FC1).
  const cv::Mat& vignetting() const { return vignetting_; }

 private:
  void PrepareMaps(cv::Size radiance_size, int oversampling) const;
  Eigen::Matrix3d CameraFromCollimator() const;
  // Unit ray (camera frame) of the centre of camera pixel (u, v): Unproject iterates on the lens
  // distortion, so it runs once per camera rather than on every mount change and map.
  Eigen::Vector3d PixelRay(int u, int v) const;
  Eigen::Vector2d ScreenFromCameraRay(const Eigen::Matrix3d& collimator_from_camera,
                                      const Eigen::Vector3d& ray) const;

  SyntheticOpticsOptions options_;
  MountAttitude mount_;
  cv::Mat vignetting_;
  cv::Mat pixel_rays_;  // CV_64FC3, camera size: Unproject of every pixel centre (never changed)
  // Lazily built for the radiance screen last seen.
  mutable cv::Size prepared_size_;
  mutable int prepared_oversampling_ = 0;
  mutable cv::Mat map_x_, map_y_;  // CV_32FC1, radiance-sample coordinates (centres at 0)
  mutable cv::Mat kernel_x_, kernel_y_;
};

// Sensor frame (CV_8UC1 or CV_16UC1) from photons per pixel, with or without noise.
cv::Mat SensorFrame(const cv::Mat& photons,
                    const EmvaSensorOptions& sensor,
                    bool noise,
                    const SensorFixedPatterns& patterns,
                    std::uint64_t frame_seed);

}  // namespace celestim
