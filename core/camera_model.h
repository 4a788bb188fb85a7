// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Pinhole camera with optional Brown–Conrady distortion (OpenCV's k1, k2, p1, p2, k3 model).
//
// Image coordinates are continuous pixels: the image spans [0, width] × [0, height], the centre
// of pixel (col, row) is at (col + 0.5, row + 0.5), +u right, +v down. The default principal
// point is the image centre (width/2, height/2). (OpenCV puts pixel centres at integers: its
// cx, cy equal ours minus 0.5.) Camera frame: +Z boresight, +X right, +Y down (core/frames.h).
//
// Projection of x_in_camera = (X, Y, Z), Z > 0:
//   x = X/Z, y = Y/Z, r² = x² + y²
//   x_d = x (1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2 x²)
//   y_d = y (1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2 y²) + 2 p2 x y
//   u = fx x_d + cx,  v = fy y_d + cy

#include <Eigen/Core>
#include <limits>
#include <optional>

namespace celestim {

struct BrownConrady {
  double k1 = 0, k2 = 0, k3 = 0;  // radial coefficients
  double p1 = 0, p2 = 0;          // tangential coefficients
  bool IsZero() const { return k1 == 0 && k2 == 0 && k3 == 0 && p1 == 0 && p2 == 0; }
  bool operator==(const BrownConrady&) const = default;
};

class CameraModel {
 public:
  CameraModel() = default;
  // Focal lengths and principal point in pixels.
  CameraModel(int width_px,
              int height_px,
              double fx_px,
              double fy_px,
              double cx_px,
              double cy_px,
              BrownConrady distortion = {});

  // Square pixels; `fov_rad` is the full field of view across the image width (or height when
  // `fov_across_height`), principal point at the image centre.
  static CameraModel FromFieldOfView(int width_px,
                                     int height_px,
                                     double fov_rad,
                                     bool fov_across_height = false);
  // Focal length and pixel pitch in the same length unit (e.g. both in metres).
  static CameraModel FromFocalLength(int width_px,
                                     int height_px,
                                     double focal_length,
                                     double pixel_pitch);

  int width() const { return width_; }
  int height() const { return height_; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  const BrownConrady& distortion() const { return distortion_; }

  // Pixel of a camera-frame point; nullopt behind the camera (Z <= 0) or at or beyond the
  // distortion's fold (FoldRadius: there the polynomial turns back, and a point far outside the
  // field would land inside the image). May fall outside the image.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& x_in_camera) const;
  // Unit ray direction (camera frame, Z > 0) through an image point; inverts the distortion by
  // Newton iteration (exact to ~1e-12 px inside the image for realistic lenses). NaN components
  // when no undistorted point inside the fold maps to `pixel` (beyond the lens's image circle).
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel) const;
  // The same size, intrinsics and distortion (the same rays).
  bool operator==(const CameraModel&) const = default;

  // Radial distortion r_d = r (1 + k1 r² + k2 r⁴ + k3 r⁶) of the normalised radius r: the
  // smallest r > 0 where dr_d/dr = 0 (infinity when it never turns back within r = 10, 84°).
  double FoldRadius() const { return fold_radius_; }
  // The largest distorted radius the lens reaches (r_d at the fold; infinity without a fold), and
  // the largest normalised distorted radius of the image's corners: a camera whose corners lie
  // beyond the lens's reach has pixels that no ray reaches (Scene files refuse it).
  double MaxDistortedRadius() const;
  double CornerDistortedRadius() const;

  // Normalised image coordinates before/after distortion.
  Eigen::Vector2d Distort(const Eigen::Vector2d& undistorted) const;
  // NaN when the iteration does not converge to a point inside the fold.
  Eigen::Vector2d Undistort(const Eigen::Vector2d& distorted) const;

 private:
  int width_ = 0, height_ = 0;
  double fx_ = 1, fy_ = 1, cx_ = 0, cy_ = 0;
  BrownConrady distortion_;
  double fold_radius_ = std::numeric_limits<double>::infinity();
};

}  // namespace celestim
