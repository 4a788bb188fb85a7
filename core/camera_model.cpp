// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/camera_model.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace celestim {
namespace {

double RadialDistortion(const BrownConrady& d, double r) {
  const double r2 = r * r;
  return r * (1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3)));
}

// dr_d/dr = 1 + 3 k1 r² + 5 k2 r⁴ + 7 k3 r⁶: its first zero, found by a scan fine enough for any
// lens (steps of 10⁻³ in r) and refined by bisection.
double FoldRadiusOf(const BrownConrady& d) {
  const auto slope = [&](double r) {
    const double r2 = r * r;
    return 1 + r2 * (3 * d.k1 + r2 * (5 * d.k2 + r2 * 7 * d.k3));
  };
  if (d.k1 == 0 && d.k2 == 0 && d.k3 == 0) return std::numeric_limits<double>::infinity();
  constexpr double kStep = 1e-3, kLargest = 10.0;
  for (double r = kStep; r <= kLargest; r += kStep) {
    if (slope(r) > 0) continue;
    double lo = r - kStep, hi = r;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (slope(mid) > 0 ? lo : hi) = mid;
    }
    return lo;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

CameraModel::CameraModel(int width_px,
                         int height_px,
                         double fx_px,
                         double fy_px,
                         double cx_px,
                         double cy_px,
                         BrownConrady distortion)
    : width_(width_px),
      height_(height_px),
      fx_(fx_px),
      fy_(fy_px),
      cx_(cx_px),
      cy_(cy_px),
      distortion_(distortion),
      fold_radius_(FoldRadiusOf(distortion)) {}

double CameraModel::MaxDistortedRadius() const {
  if (!std::isfinite(fold_radius_)) return std::numeric_limits<double>::infinity();
  return RadialDistortion(distortion_, fold_radius_);
}

double CameraModel::CornerDistortedRadius() const {
  double largest = 0;
  for (const double u : {0.0, static_cast<double>(width_)}) {
    for (const double v : {0.0, static_cast<double>(height_)}) {
      largest = std::max(largest, std::hypot((u - cx_) / fx_, (v - cy_) / fy_));
    }
  }
  return largest;
}

CameraModel CameraModel::FromFieldOfView(int width_px,
                                         int height_px,
                                         double fov_rad,
                                         bool fov_across_height) {
  const double extent_px = fov_across_height ? height_px : width_px;
  const double f_px = 0.5 * extent_px / std::tan(0.5 * fov_rad);
  return CameraModel(width_px, height_px, f_px, f_px, 0.5 * width_px, 0.5 * height_px);
}

CameraModel CameraModel::FromFocalLength(int width_px,
                                         int height_px,
                                         double focal_length,
                                         double pixel_pitch) {
  const double f_px = focal_length / pixel_pitch;
  return CameraModel(width_px, height_px, f_px, f_px, 0.5 * width_px, 0.5 * height_px);
}

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& p) const {
  if (distortion_.IsZero()) return p;
  const auto& d = distortion_;
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  return {x * radial + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x),
          y * radial + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y};
}

// Newton's method on Distort(p) − target with the analytic 2×2 Jacobian; the plain fixed-point
// iteration OpenCV uses converges slowly (or not at all) for strong distortion at the corners.
Eigen::Vector2d CameraModel::Undistort(const Eigen::Vector2d& target) const {
  if (distortion_.IsZero()) return target;
  const auto& d = distortion_;
  Eigen::Vector2d p = target;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const double x = p.x(), y = p.y();
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
    const double dradial_dr2 = d.k1 + r2 * (2 * d.k2 + 3 * d.k3 * r2);
    Eigen::Matrix2d jacobian;
    jacobian(0, 0) = radial + 2 * x * x * dradial_dr2 + 2 * d.p1 * y + 6 * d.p2 * x;
    jacobian(0, 1) = 2 * x * y * dradial_dr2 + 2 * d.p1 * x + 2 * d.p2 * y;
    jacobian(1, 0) = 2 * x * y * dradial_dr2 + 2 * d.p1 * x + 2 * d.p2 * y;
    jacobian(1, 1) = radial + 2 * y * y * dradial_dr2 + 6 * d.p1 * y + 2 * d.p2 * x;
    const Eigen::Vector2d residual = Distort(p) - target;
    const Eigen::Vector2d step = jacobian.partialPivLu().solve(residual);
    p -= step;
    if (step.squaredNorm() < 1e-30) break;
  }
  // Beyond the lens's largest radius Newton wanders or settles on the far side of the fold; that
  // point is not the ray through the pixel, and no such ray exists.
  const double residual = (Distort(p) - target).norm();
  if (!(residual <= 1e-9 * std::max(1.0, target.norm())) || !(p.norm() < fold_radius_)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  return p;
}

std::optional<Eigen::Vector2d> CameraModel::Project(const Eigen::Vector3d& x_in_camera) const {
  if (!(x_in_camera.z() > 0)) return std::nullopt;
  if (!(x_in_camera.head<2>().norm() < fold_radius_ * x_in_camera.z())) return std::nullopt;
  const Eigen::Vector2d distorted = Distort(x_in_camera.head<2>() / x_in_camera.z());
  return Eigen::Vector2d(fx_ * distorted.x() + cx_, fy_ * distorted.y() + cy_);
}

Eigen::Vector3d CameraModel::Unproject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d distorted((pixel.x() - cx_) / fx_, (pixel.y() - cy_) / fy_);
  const Eigen::Vector2d p = Undistort(distorted);
  return Eigen::Vector3d(p.x(), p.y(), 1.0).normalized();
}

}  // namespace celestim
