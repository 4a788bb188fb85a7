// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/stars.h"

#include <spdlog/spdlog.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <set>

#include "render/radiometry.h"

namespace celestim {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Φ((x − mean) / σ): the Gaussian's integral up to x.
double GaussianCdf(double x, double mean, double sigma) {
  return 0.5 * std::erfc(-(x - mean) / (sigma * std::numbers::sqrt2));
}

std::string CatalogId(const CatalogStar& star) {
  if (star.hip == 0) return "celestim-stellarium " + std::to_string(star.index);
  std::string id = "HIP " + std::to_string(star.hip);
  if (star.component) id += std::string(" ") + star.component;
  return id;
}

}  // namespace

Eigen::Vector3d ApparentDirection(const CatalogStar& star,
                                  double years_from_j2000,
                                  const ObserverState& observer,
                                  bool aberration) {
  Eigen::Vector3d direction =
      (star.direction_icrs + star.proper_motion_rad_yr * years_from_j2000).normalized();
  if (star.parallax_rad > 0) {
    const double distance_m = kAstronomicalUnit_m / star.parallax_rad;
    direction = (direction * distance_m - observer.position_m).normalized();
  }
  if (aberration && !observer.velocity_m_s.isZero(0)) {
    // u' = (u / γ + (1 + u·β / (1 + 1/γ)) β) / (1 + u·β)  (special relativity).
    const Eigen::Vector3d beta = observer.velocity_m_s / kSpeedOfLight_m_s;
    const double inv_gamma = std::sqrt(1.0 - beta.squaredNorm());
    const double u_beta = direction.dot(beta);
    direction =
        ((inv_gamma * direction + (1.0 + u_beta / (1.0 + inv_gamma)) * beta) / (1.0 + u_beta))
            .normalized();
  }
  return direction;
}

double StarIrradiance_W_m2(const SceneDesc& scene, double v_mag, double b_v) {
  if (scene.sensor && scene.sensor->band_radiometry)
    return scene.sensor->band_radiometry->StarIrradiance_W_m2(v_mag, b_v);
  return GreyStarIrradiance_W_m2(v_mag);
}

StarField StarsInField(const StarCatalog& catalog,
                       const SceneDesc& scene,
                       const GeometrySample& sample,
                       const std::function<bool(const Eigen::Vector3d&)>& occluded) {
  const StarsDesc& desc = *scene.stars;
  const CameraModel& camera = scene.camera;
  StarField field;
  field.catalog_stars = catalog.stars().size();
  field.catalog_complete_to_v = catalog.faintest_magnitude();
  field.catalog_without_proper_motion = catalog.num_without_proper_motion();
  if (desc.magnitude_limit > catalog.faintest_magnitude()) {
    char text[200];
    std::snprintf(text,
                  sizeof(text),
                  "stars: magnitude_limit %.2f is beyond the catalogue's completeness (V %.2f): "
                  "most stars fainter than that are missing",
                  desc.magnitude_limit,
                  catalog.faintest_magnitude());
    field.warnings.push_back(text);
  }
  const Eigen::Matrix3d inertial_from_camera = sample.camera.orientation.toRotationMatrix();
  const Eigen::Matrix3d icrs_from_camera = desc.icrs_from_inertial * inertial_from_camera;
  const Eigen::Matrix3d camera_from_icrs = icrs_from_camera.transpose();
  ObserverState observer;
  observer.position_m = desc.origin_position_m + desc.icrs_from_inertial * sample.camera.position_m;
  observer.velocity_m_s =
      desc.origin_velocity_m_s + desc.icrs_from_inertial * sample.camera.velocity_m_s;
  const double years = desc.epoch_julian_year - 2000.0;

  // The Sun in the field: celestim renders no solar disk nor stray light; say so.
  const Eigen::Vector3d sun_in_camera =
      inertial_from_camera.transpose() * sample.sun.DirectionFrom(sample.camera.position_m);
  if (const auto sun_pixel = camera.Project(sun_in_camera)) {
    if (sun_in_camera.z() > 0 && sun_pixel->x() >= 0 && sun_pixel->y() >= 0 &&
        sun_pixel->x() < camera.width() && sun_pixel->y() < camera.height()) {
      field.sun_in_field = true;
      field.warnings.push_back(
          "the Sun is in the field of view: its disk and stray light are not rendered");
    }
  }

  // The cone holding the image: the widest corner ray, plus a margin for proper motion over
  // the epoch, aberration (≤ 0.01°) and the deposit's reach.
  double half_angle = 0;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0),
                                        Eigen::Vector2d(camera.width(), 0),
                                        Eigen::Vector2d(0, camera.height()),
                                        Eigen::Vector2d(camera.width(), camera.height())}) {
    const Eigen::Vector3d ray = camera.Unproject(corner);
    half_angle = ray.allFinite() ? std::max(half_angle, std::acos(std::clamp(ray.z(), -1.0, 1.0)))
                                 : std::numbers::pi;
  }
  const double margin_rad = 0.5 * std::numbers::pi / 180.0 + std::abs(years) * 5e-5;
  std::vector<std::uint32_t> candidates;
  catalog.StarsNear(
      icrs_from_camera.col(2), std::min(half_angle + margin_rad, std::numbers::pi), candidates);
  const double reach_px = std::max(1.0, 4.0 * desc.psf_sigma_px);
  for (const std::uint32_t i : candidates) {
    const CatalogStar& star = catalog.stars()[i];
    const Eigen::Vector3d apparent = ApparentDirection(star, years, observer, desc.aberration);
    const Eigen::Vector3d in_camera = camera_from_icrs * apparent;
    if (!(in_camera.z() > 0)) continue;
    const auto pixel = camera.Project(in_camera);
    if (!pixel || pixel->x() < -reach_px || pixel->y() < -reach_px ||
        pixel->x() > camera.width() + reach_px || pixel->y() > camera.height() + reach_px) {
      continue;
    }
    StarImage image;
    image.star = &star;
    image.apparent_icrs = apparent;
    image.pixel = *pixel;
    image.pixel_undistorted = {camera.fx() * in_camera.x() / in_camera.z() + camera.cx(),
                               camera.fy() * in_camera.y() / in_camera.z() + camera.cy()};
    image.irradiance_W_m2 = StarIrradiance_W_m2(scene, star.v_mag, star.b_v);
    image.occluded = occluded(in_camera);
    field.stars.push_back(image);
  }
  std::sort(field.stars.begin(), field.stars.end(), [](const StarImage& a, const StarImage& b) {
    return a.star->v_mag != b.star->v_mag ? a.star->v_mag < b.star->v_mag
                                          : a.star->index < b.star->index;
  });
  return field;
}

void DepositStar(const CameraModel& camera,
                 const Eigen::Vector2d& pixel,
                 double irradiance_W_m2,
                 double sigma_px,
                 cv::Mat& radiance) {
  const auto add = [&](int row, int col, double weight) {
    if (row < 0 || col < 0 || row >= radiance.rows || col >= radiance.cols || weight <= 0) return;
    radiance.at<float>(row, col) += static_cast<float>(
        weight * irradiance_W_m2 / PixelSolidAngle(camera, {col + 0.5, row + 0.5}));
  };
  if (sigma_px <= 0) {
    const double x = pixel.x() - 0.5, y = pixel.y() - 0.5;  // pixel-centre coordinates
    const int col0 = static_cast<int>(std::floor(x)), row0 = static_cast<int>(std::floor(y));
    const double fx = x - col0, fy = y - row0;
    add(row0, col0, (1 - fx) * (1 - fy));
    add(row0, col0 + 1, fx * (1 - fy));
    add(row0 + 1, col0, (1 - fx) * fy);
    add(row0 + 1, col0 + 1, fx * fy);
    return;
  }
  // ±5σ holds all but 6e-7 of the light, symmetrically, so the centroid stays put.
  const int reach = static_cast<int>(std::ceil(5.0 * sigma_px));
  const int col_c = static_cast<int>(std::floor(pixel.x())),
            row_c = static_cast<int>(std::floor(pixel.y()));
  std::vector<double> wx(2 * reach + 1), wy(2 * reach + 1);
  for (int k = -reach; k <= reach; ++k) {
    wx[k + reach] = GaussianCdf(col_c + k + 1, pixel.x(), sigma_px) -
                    GaussianCdf(col_c + k, pixel.x(), sigma_px);
    wy[k + reach] = GaussianCdf(row_c + k + 1, pixel.y(), sigma_px) -
                    GaussianCdf(row_c + k, pixel.y(), sigma_px);
  }
  for (int dr = -reach; dr <= reach; ++dr)
    for (int dc = -reach; dc <= reach; ++dc)
      add(row_c + dr, col_c + dc, wx[dc + reach] * wy[dr + reach]);
}

void WarnOnce(const std::string& warning) {
  static std::mutex mutex;
  static std::set<std::string> seen;
  const std::lock_guard<std::mutex> lock(mutex);
  if (seen.insert(warning).second) spdlog::warn("{}", warning);
}

nlohmann::json StarsRecord(const StarField& field, const SceneDesc& scene) {
  nlohmann::json stars = nlohmann::json::array();
  std::size_t visible = 0;
  for (const StarImage& image : field.stars) {
    const Eigen::Vector3d& d = image.apparent_icrs;
    double ra_deg = std::atan2(d.y(), d.x()) * kRadToDeg;
    if (ra_deg < 0) ra_deg += 360.0;
    nlohmann::json entry = {
        {"id", CatalogId(*image.star)},
        {"v_mag", image.star->v_mag},
        {"b_v", image.star->b_v},
        {"ra_deg", ra_deg},
        {"dec_deg", std::asin(std::clamp(d.z(), -1.0, 1.0)) * kRadToDeg},
        {"pixel_undistorted", {image.pixel_undistorted.x(), image.pixel_undistorted.y()}},
        {"pixel", {image.pixel.x(), image.pixel.y()}},
        {"irradiance_W_m2", image.irradiance_W_m2},
        {"occluded", image.occluded}};
    if (scene.sensor) {
      const SensorDesc& sensor = *scene.sensor;
      const CameraModel& camera = scene.camera;
      const double x = (image.pixel.x() - camera.cx()) / camera.fx();
      const double y = (image.pixel.y() - camera.cy()) / camera.fy();
      const double cos_theta = 1.0 / std::sqrt(1.0 + x * x + y * y);
      const double aperture_m2 =
          std::numbers::pi * 0.25 * sensor.aperture_diameter_m * sensor.aperture_diameter_m;
      entry["electrons"] = image.occluded ? 0.0
                                          : image.irradiance_W_m2 * aperture_m2 * cos_theta *
                                                sensor.exposure_s * sensor.transmission *
                                                sensor.ElectronsPerJoule();
    }
    visible += !image.occluded;
    stars.push_back(entry);
  }
  return {{"magnitude_limit", scene.stars->magnitude_limit},
          {"epoch_julian_year", scene.stars->epoch_julian_year},
          {"in_field", field.stars.size()},
          {"visible", visible},
          {"sun_in_field", field.sun_in_field},
          {"warnings", field.warnings},
          {"light_deflection", "ignored"},
          {"catalog",
           {{"stars", field.catalog_stars},
            {"complete_to_v", field.catalog_complete_to_v},
            {"without_proper_motion", field.catalog_without_proper_motion}}},
          {"stars", stars}};
}

}  // namespace celestim
