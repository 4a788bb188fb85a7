// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/film.h"

#include "core/errors.h"
#include "core/image_io.h"
#include "render/radiometry.h"

namespace celestim {

Film::Film(const SceneDesc& scene, int bit_depth)
    : camera_(scene.camera),
      sensor_(scene.sensor),
      radiance_full_scale_(scene.RadianceFullScale()),
      bit_depth_(bit_depth) {
  if (bit_depth < 1 || bit_depth > 16) {
    throw InputError("image bit depth " + std::to_string(bit_depth) + " is not in 1..16");
  }
}

cv::Mat Film::Electrons(const cv::Mat& radiance) const {
  if (!sensor_) return {};
  return ElectronsFromRadiance(radiance, camera_, *sensor_);
}

cv::Mat Film::Digital(const cv::Mat& radiance) const {
  return Digital(radiance, Electrons(radiance));
}

cv::Mat Film::Digital(const cv::Mat& radiance, const cv::Mat& electrons) const {
  if (sensor_) return QuantizeRadiance(electrons, sensor_->full_well_e, bit_depth_);
  return QuantizeRadiance(radiance, radiance_full_scale_, bit_depth_);
}

}  // namespace celestim
