// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Geometric calibration of the bench: camera intrinsics as seen through the collimator, and the
// screen → camera mapping, parametric and dense (docs/calibration.md).
//
// 1. Views. Through a collimator the screen is at infinity, so one view only fixes K·R (the
//    principal point trades exactly against the screen's decentre). The camera is therefore
//    turned on its pitch/yaw stage between `views` attitudes (view 0 is home, used afterwards).
//    Each view: a ChArUco board (identification and a homography prior), then phase-shift
//    sequences along both screen axes, giving the screen point of every camera pixel.
// 2. Intrinsics and bench model. cv::calibrateCamera on the screen's tangent-plane coordinates
//    of sampled camera pixels (a planar target that absorbs decentre and scale) starts a
//    Levenberg–Marquardt adjustment of the whole model over all views: camera K and
//    Brown–Conrady, screen focal length f_screen, collimator axis c_screen and radial
//    distortion, one rotation R_v per view. The home view's part is the parametric mapping
//      camera_px = K · distort(dehomog(R_0 · (t_d, 1))),  t = (s − c_screen) / f_screen,
//      t_d = t (1 + kc1 |t|² + kc2 |t|⁴).
// 3. Dense mapping: the home view's camera → screen map, and its inverse per screen pixel
//    (screen → camera) by iterating u ← u + P(s) − P(camera_to_screen(u)) from the parametric P.
// Residuals: the parametric model against the home phase samples; the dense map against the
// home ChArUco corners (limited by the corner detector, about 0.1 px).

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>

#include "calibration/patterns.h"
#include "camera_drivers/camera.h"
#include "core/camera_model.h"
#include "display/display.h"

namespace celestim {

struct ParametricMapping {
  Eigen::Matrix3d homography = Eigen::Matrix3d::Identity();  // tangent plane → camera normalised
  double kc1 = 0, kc2 = 0;                                   // collimator radial distortion
  double screen_focal_px = 1;                                // f_c / pitch
  Eigen::Vector2d screen_centre_px = Eigen::Vector2d::Zero();
  CameraModel camera;

  std::optional<Eigen::Vector2d> ScreenToCamera(const Eigen::Vector2d& screen_px) const;
};

struct Residuals {
  double rms_px = 0;
  double max_px = 0;
  int count = 0;
};

struct GeometricCalibration {
  CameraModel camera;            // intrinsics through the collimator
  double intrinsics_rms_px = 0;  // cv::calibrateCamera reprojection RMS over all views
  int views = 0;
  ParametricMapping parametric;
  Residuals parametric_residuals;  // parametric model vs the home view's phase-shift samples
  Residuals dense_residuals;  // dense map vs the home view's ChArUco corners (detector-limited)
  // Dense maps, CV_32FC1, NaN where unknown. Screen → camera: screen size, camera pixels.
  // Camera → screen: camera size, screen pixels.
  cv::Mat screen_to_camera_x, screen_to_camera_y;
  cv::Mat camera_to_screen_x, camera_to_screen_y;
  // Home-view ChArUco correspondences (for residual plots and re-checks).
  std::vector<cv::Point2d> corners_screen_px, corners_camera_px;
  int pattern_frames = 0;  // frames shown

  // Bilinear sample of the dense screen → camera map (nullopt where unknown).
  std::optional<Eigen::Vector2d> DenseScreenToCamera(const Eigen::Vector2d& screen_px) const;
};

struct GeometricOptions {
  int views = 5;                 // ≥ 3 attitudes for the intrinsics (view 0 is home)
  double view_angle_rad = 0.07;  // stage rotation of views 1 … (about 4°)
  int charuco_squares = 0;       // along the screen's shorter side (0: ~40 camera px each)
  PhaseShiftOptions phase;
  int frames_per_pattern = 1;               // grabs averaged per pattern
  int settle_frames = 0;                    // grabs discarded after each Show (real cameras: 2)
  double collimator_focal_length_mm = 180;  // nominal, for the tangent coordinates
  double screen_pitch_um = 44.1;
  bool fix_k3 = true;  // Brown–Conrady k3 held at 0
  bool progress = true;

  void Check() const;
};

// Attitude of view `view` (0 home): the stage angles the operator (or a mock) applies.
struct ViewAttitude {
  double pitch_rad = 0;
  double yaw_rad = 0;
};
ViewAttitude CalibrationViewAttitude(int view, const GeometricOptions& options);

// Called before view `view` is grabbed: turn the camera to `attitude` (view 0: home).
using SetViewFunction = std::function<void(int view, const ViewAttitude& attitude)>;

// Runs the whole geometric calibration on a display and a camera (started if not streaming).
// Throws InputError when the board is not seen in a view or the fit fails.
GeometricCalibration CalibrateGeometry(Display& display,
                                       Camera& camera,
                                       const GeometricOptions& options,
                                       const SetViewFunction& set_view);

// Re-measures the home view's camera → screen map with the fine phase sequences (the stored map
// as the prior) and compares it with the stored one: residuals in camera pixels (screen-pixel
// differences divided by the screen pixels per camera pixel at the centre).
Residuals RecheckGeometry(Display& display,
                          Camera& camera,
                          const GeometricCalibration& calibration,
                          const GeometricOptions& options);

// Pieces, for tests and benches.
struct ViewCorners {
  std::vector<cv::Point2d> screen_px, camera_px;
};
// Intrinsics from several views (view 0 home); returns the reprojection RMS.
double EstimateIntrinsics(const std::vector<ViewCorners>& views,
                          cv::Size camera_size,
                          const GeometricOptions& options,
                          cv::Size screen_size,
                          CameraModel& camera,
                          std::vector<Eigen::Vector3d>* view_rotations = nullptr);
// Adjusts the whole bench model over all views (camera K and Brown–Conrady, screen focal
// length, collimator axis and radial distortion, one rotation per view) from a start; returns
// the RMS residual (camera pixels) and the home view's mapping.
double AdjustBench(const std::vector<ViewCorners>& views,
                   cv::Size screen_size,
                   const GeometricOptions& options,
                   CameraModel& camera,
                   const std::vector<Eigen::Vector3d>& initial_rotations,
                   ParametricMapping& home);
// Screen → camera maps (screen size) from camera → screen maps and the parametric mapping.
void InvertDenseMap(const cv::Mat& camera_to_screen_x,
                    const cv::Mat& camera_to_screen_y,
                    const ParametricMapping& parametric,
                    cv::Size screen_size,
                    cv::Mat& screen_to_camera_x,
                    cv::Mat& screen_to_camera_y);
// Correspondences sampled from camera → screen maps every `step_px` camera pixels, at least
// `margin_px` from the camera's edge and (when screen_size is given) 4 px inside the screen.
ViewCorners SampleCorrespondences(const cv::Mat& camera_to_screen_x,
                                  const cv::Mat& camera_to_screen_y,
                                  int step_px,
                                  int margin_px,
                                  cv::Size screen_size = {});
Residuals ParametricResiduals(const ParametricMapping& mapping, const ViewCorners& corners);
Residuals DenseResiduals(const GeometricCalibration& calibration, const ViewCorners& corners);

// Residual plot: camera-size PNG with each corner's residual vector magnified.
void WriteResidualPlot(const std::string& path,
                       cv::Size camera_size,
                       const ViewCorners& corners,
                       const std::function<std::optional<Eigen::Vector2d>(Eigen::Vector2d)>& model,
                       double magnification);

// Mean of `count` grabs after `settle` discarded ones (CV_32FC1). Throws InputError when the
// camera gives no complete frame.
cv::Mat GrabAverage(Camera& camera, int count, int settle);

}  // namespace celestim
