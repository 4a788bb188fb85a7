// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Sun and sensor radiometry: solar irradiance from heliocentric distance, the solar disk's angular
// size, and radiance at the aperture → photo-electrons collected by a pixel.

#include <opencv2/core.hpp>

#include "core/camera_model.h"
#include "core/scene_description.h"

namespace celestim {

inline constexpr double kAstronomicalUnit_m = 1.495978707e11;
inline constexpr double kSolarRadius_m = 6.957e8;      // IAU 2015 nominal
inline constexpr double kSolarConstant_W_m2 = 1361.0;  // total solar irradiance at 1 au
inline constexpr double kPlanck_J_s = 6.62607015e-34;
inline constexpr double kSpeedOfLight_m_s = 299792458.0;

// Irradiance at heliocentric distance `distance_m`: 1361 W/m² × (1 au / d)².
double SolarIrradianceAt(double distance_m);
// Angular radius of the solar disk seen from `distance_m`, radians.
double SolarAngularRadius(double distance_m);

// Solid angle of the pixel whose centre is at `pixel`, steradians, for the undistorted pinhole:
// cos³θ / (fx fy), θ the angle of its ray from the boresight.
double PixelSolidAngle(const CameraModel& camera, const Eigen::Vector2d& pixel);

// Electrons per pixel from radiance (CV_32FC1, W m⁻² sr⁻¹): power through the aperture
// L · (π D²/4) · Ω_pixel · cos θ, times exposure, transmission and quantum efficiency, divided by
// the energy of a photon: h c / λ at the effective wavelength, or with a band the photons per
// joule of in-band sunlight (core/spectral.h).
cv::Mat ElectronsFromRadiance(const cv::Mat& radiance,
                              const CameraModel& camera,
                              const SensorDesc& sensor);

}  // namespace celestim
