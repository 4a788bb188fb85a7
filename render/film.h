// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The film of a scene: rendered radiance → electrons (when the scene has a sensor) → digital
// numbers. The one place the renderer's output becomes an image, used by `celestim render`, the
// HIL render stage and the dataset generator (as pbrt-v4's Film owns its PixelSensor).
//
// Digital numbers are electrons / full well (with a sensor) or radiance / radiance full scale
// (without), times 2^bits − 1, rounded to nearest and saturated: a pixel above full scale is
// full scale, however bright (core/image_io.h QuantizeRadiance).

#include <opencv2/core.hpp>
#include <optional>

#include "core/scene_description.h"

namespace celestim {

class Film {
 public:
  // `bit_depth` 1..16 bits of the digital image (CV_8UC1 up to 8 bits, else CV_16UC1).
  Film(const SceneDesc& scene, int bit_depth);
  // At the scene's own image bit depth.
  explicit Film(const SceneDesc& scene) : Film(scene, scene.image.bit_depth) {}

  bool has_sensor() const { return sensor_.has_value(); }
  int bit_depth() const { return bit_depth_; }

  // Electrons per pixel (CV_32FC1) from radiance; an empty Mat when the scene has no sensor.
  cv::Mat Electrons(const cv::Mat& radiance) const;
  // The digital image of `radiance`.
  cv::Mat Digital(const cv::Mat& radiance) const;
  // The digital image when the electrons were already computed (`electrons` from Electrons();
  // ignored without a sensor).
  cv::Mat Digital(const cv::Mat& radiance, const cv::Mat& electrons) const;

 private:
  CameraModel camera_;
  std::optional<SensorDesc> sensor_;
  double radiance_full_scale_;
  int bit_depth_;
};

}  // namespace celestim
