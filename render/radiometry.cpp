// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/radiometry.h"

#include <cmath>
#include <numbers>

namespace celestim {

double SolarIrradianceAt(double distance_m) {
  const double distance_au = distance_m / kAstronomicalUnit_m;
  return kSolarConstant_W_m2 / (distance_au * distance_au);
}

double SolarAngularRadius(double distance_m) {
  // Inside the Sun the disk fills the half space: π/2, not the NaN of asin(> 1).
  return distance_m > kSolarRadius_m ? std::asin(kSolarRadius_m / distance_m)
                                     : std::numbers::pi / 2;
}

double PixelSolidAngle(const CameraModel& camera, const Eigen::Vector2d& pixel) {
  const double x = (pixel.x() - camera.cx()) / camera.fx();
  const double y = (pixel.y() - camera.cy()) / camera.fy();
  const double cos_theta = 1.0 / std::sqrt(1.0 + x * x + y * y);
  return cos_theta * cos_theta * cos_theta / (camera.fx() * camera.fy());
}

cv::Mat ElectronsFromRadiance(const cv::Mat& radiance,
                              const CameraModel& camera,
                              const SensorDesc& sensor) {
  CV_Assert(radiance.type() == CV_32FC1);
  const double aperture_area_m2 =
      std::numbers::pi * 0.25 * sensor.aperture_diameter_m * sensor.aperture_diameter_m;
  const double electrons_per_joule =
      sensor.exposure_s * sensor.transmission * sensor.ElectronsPerJoule();
  cv::Mat electrons(radiance.size(), CV_32FC1);
  for (int row = 0; row < radiance.rows; ++row) {
    const float* in = radiance.ptr<float>(row);
    float* out = electrons.ptr<float>(row);
    for (int col = 0; col < radiance.cols; ++col) {
      const Eigen::Vector2d pixel(col + 0.5, row + 0.5);
      const double x = (pixel.x() - camera.cx()) / camera.fx();
      const double y = (pixel.y() - camera.cy()) / camera.fy();
      const double cos_theta = 1.0 / std::sqrt(1.0 + x * x + y * y);
      // Ω_pixel · cos θ = cos⁴θ / (fx fy): the natural vignetting of a pinhole.
      const double etendue_m2_sr = aperture_area_m2 * PixelSolidAngle(camera, pixel) * cos_theta;
      out[col] = static_cast<float>(in[col] * etendue_m2_sr * electrons_per_joule);
    }
  }
  return electrons;
}

}  // namespace celestim
