// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Single-channel float textures with bilinear filtering, for albedo (I/F scaling) maps.
//
// Texel (col, row) has its centre at (col + 0.5, row + 0.5) in texture pixel coordinates, as
// image pixels do (core/camera_model.h).

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "core/scene_description.h"

namespace celestim {

class Texture {
 public:
  // Reads an 8-bit, 16-bit or float image (PNG, JPEG, TIFF, ...): integer images are divided by
  // their largest value, colour is turned into luminance. Throws InputError naming the file.
  static Texture Load(const std::string& path);
  // `image`: CV_32FC1, not empty.
  explicit Texture(cv::Mat image);

  int width() const { return image_.cols; }
  int height() const { return image_.rows; }

  // Bilinear value at texture pixel coordinates (x, y); wraps around or clamps at each border.
  double Bilinear(double x, double y, bool wrap_x, bool wrap_y) const;
  // Equirectangular lookup of the direction of `point_in_body` from the body's origin.
  double SampleEquirectangular(const Eigen::Vector3d& point_in_body,
                               bool longitude_from_zero) const;
  // Lookup at texture coordinates (u right, v up), repeating outside [0, 1).
  double SampleUv(double u, double v) const;

 private:
  cv::Mat image_;  // CV_32FC1
};

}  // namespace celestim
