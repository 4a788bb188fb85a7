// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The star background (docs/stars.md): apparent places of catalogue stars, their in-band
// irradiance, and their deposit on the focal plane as point sources.
//
// Apparent place: proper motion from J2000.0 to the scene's epoch, parallax from the observer's
// barycentric position, and stellar aberration for its barycentric velocity (special relativity).
// Light deflection by the Sun (1.75″ at the solar limb, 4 mas at 90° from the Sun) is ignored.

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "core/scene_description.h"
#include "core/star_catalog.h"

namespace celestim {

struct ObserverState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    // barycentric, ICRS axes
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();  // barycentric, ICRS axes
};

// Apparent direction (ICRS axes, unit) of `star` at `years_from_j2000` (Julian years, TT) for
// `observer`; aberration only when `aberration`.
Eigen::Vector3d ApparentDirection(const CatalogStar& star,
                                  double years_from_j2000,
                                  const ObserverState& observer,
                                  bool aberration);

// Irradiance at the aperture in the scene's radiometry: the solar in-band irradiance giving the
// star's electrons with a sensor band (core/spectral.h), else the grey model.
double StarIrradiance_W_m2(const SceneDesc& scene, double v_mag, double b_v);

struct StarImage {
  const CatalogStar* star = nullptr;
  Eigen::Vector3d apparent_icrs;
  Eigen::Vector2d pixel_undistorted;  // pinhole projection of the apparent direction
  Eigen::Vector2d pixel;              // through the lens distortion: where the light lands
  double irradiance_W_m2 = 0;
  bool occluded = false;  // behind a resolved body
};

struct StarField {
  std::vector<StarImage> stars;  // every catalogue star whose light lands on the image
  std::vector<std::string> warnings;
  bool sun_in_field = false;
  // The catalogue read: its stars, the magnitude its files are complete to, and how many of its
  // stars (Tycho-2 without a Hipparcos number) stay at their J2000 position.
  std::size_t catalog_stars = 0;
  double catalog_complete_to_v = 0;
  std::size_t catalog_without_proper_motion = 0;
};

// The stars of `catalog` on the image of `sample` (the scene must have a "stars" block);
// `occluded(direction_in_camera)` tells whether a body hides that direction.
StarField StarsInField(const StarCatalog& catalog,
                       const SceneDesc& scene,
                       const GeometrySample& sample,
                       const std::function<bool(const Eigen::Vector3d&)>& occluded);

// Adds a point source of `irradiance_W_m2` at `pixel` to `radiance` (W m⁻² sr⁻¹): a Gaussian of
// σ = sigma_px integrated over each pixel, or for σ = 0 split bilinearly over the four nearest
// pixel centres. Either keeps the light's centroid at `pixel`.
void DepositStar(const CameraModel& camera,
                 const Eigen::Vector2d& pixel,
                 double irradiance_W_m2,
                 double sigma_px,
                 cv::Mat& radiance);

// Logs a warning the first time this process sees its text (a star field's warnings repeat
// frame after frame).
void WarnOnce(const std::string& warning);

// The L1 record of the stars: per star its catalogue id, V, B−V, apparent RA/Dec, undistorted
// and distorted pixel, irradiance, electrons (with a sensor) and whether it is occluded.
nlohmann::json StarsRecord(const StarField& field, const SceneDesc& scene);

}  // namespace celestim
