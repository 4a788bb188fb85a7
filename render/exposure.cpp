// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/exposure.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace celestim {
namespace {

// Off-axis pixels move faster than the centre under a rotation or a sideways motion: by up to
// 1 + (ρ/f)² at a distance ρ from the principal point; the image diagonal bounds ρ.
double OffAxisFactor(const CameraModel& camera) {
  const double half_diagonal_px =
      0.5 * std::hypot(camera.width(), camera.height()) +
      std::hypot(camera.cx() - 0.5 * camera.width(), camera.cy() - 0.5 * camera.height());
  const double f_px = std::min(camera.fx(), camera.fy());
  return 1.0 + (half_diagonal_px / f_px) * (half_diagonal_px / f_px);
}

void PasteRows(const cv::Mat& band, int first_row, int height, cv::Mat& frame) {
  if (frame.empty()) frame = cv::Mat::zeros(height, band.cols, band.type());
  band.copyTo(frame.rowRange(first_row, first_row + band.rows));
}

void AddStats(const RenderStats& part, RenderStats& total) {
  total.primary_rays += part.primary_rays;
  total.shadow_rays += part.shadow_rays;
  total.bounce_rays += part.bounce_rays;
  total.point_bodies = std::max(total.point_bodies, part.point_bodies);
  total.amplified_triangles = std::max(total.amplified_triangles, part.amplified_triangles);
  total.amplify_seconds += part.amplify_seconds;
}

struct RowBand {
  int first_row = 0;
  int rows = 0;
};

// Bands of rows whose window centres lie within max_step_px of image motion of each other.
std::vector<RowBand> Bands(const ExposureDesc& exposure, int height, double speed_px_s) {
  if (!exposure.rolling_shutter) return {{0, height}};
  const double step_rows = exposure.max_step_px / (speed_px_s * exposure.row_time_s);
  const int rows_per_band =
      std::isfinite(step_rows) ? std::clamp(static_cast<int>(step_rows), 1, height) : height;
  std::vector<RowBand> bands;
  for (int first = 0; first < height; first += rows_per_band) {
    bands.push_back({first, std::min(rows_per_band, height - first)});
  }
  return bands;
}

}  // namespace

GeometrySample SampleAt(const GeometrySample& sample, double dt_s) {
  GeometrySample later = sample;
  later.camera = sample.camera.At(dt_s);
  for (Pose& body : later.bodies) body = body.At(dt_s);
  return later;
}

double ImageSpeedBoundPxPerS(const SceneDesc& scene,
                             const GeometrySample& sample,
                             const std::vector<double>& body_radii_m) {
  const CameraModel& camera = scene.camera;
  const double f_px = std::max(camera.fx(), camera.fy());
  const double off_axis = OffAxisFactor(camera);
  double speed = f_px * off_axis * sample.camera.angular_velocity_rad_s.norm();
  for (std::size_t b = 0; b < sample.bodies.size(); ++b) {
    const Pose& body = sample.bodies[b];
    const double radius_m = b < body_radii_m.size() ? body_radii_m[b] : 0.0;
    const double distance_m = (body.position_m - sample.camera.position_m).norm();
    // The nearest point of the body, never closer than a thousandth of its size.
    const double nearest_m = std::max(distance_m - radius_m, 1e-3 * radius_m + 1e-9);
    const double relative_speed_m_s = (body.velocity_m_s - sample.camera.velocity_m_s).norm();
    speed += f_px * off_axis * relative_speed_m_s / nearest_m;
    speed += f_px * body.angular_velocity_rad_s.norm() * radius_m / nearest_m;
  }
  return speed;
}

int TimeSamplesPerWindow(const ExposureDesc& exposure, double speed_px_s) {
  const double steps = std::ceil(speed_px_s * exposure.duration_s / exposure.max_step_px);
  int m = std::isfinite(steps) ? static_cast<int>(std::clamp(steps, 1.0, 1e6)) : 1;
  m = std::min(m, exposure.max_time_samples);
  if (m % 2 == 0) m = m + 1 <= exposure.max_time_samples ? m + 1 : m - 1;
  return std::max(m, 1);
}

CameraModel RowBandCamera(const CameraModel& camera, int first_row, int rows) {
  return CameraModel(camera.width(),
                     rows,
                     camera.fx(),
                     camera.fy(),
                     camera.cx(),
                     camera.cy() - first_row,
                     camera.distortion());
}

bool NeedsTimeIntegration(const SceneDesc& scene, const GeometrySample& sample) {
  if (!scene.exposure) return false;
  if (sample.camera.Moves()) return true;
  return std::any_of(
      sample.bodies.begin(), sample.bodies.end(), [](const Pose& body) { return body.Moves(); });
}

RenderedFrame RenderExposure(const SceneDesc& scene,
                             const GeometrySample& sample,
                             const std::vector<double>& body_radii_m,
                             const InstantRender& render) {
  const auto start = std::chrono::steady_clock::now();
  const ExposureDesc& exposure = *scene.exposure;
  const int width = scene.camera.width(), height = scene.camera.height();
  const double speed_px_s = ImageSpeedBoundPxPerS(scene, sample, body_radii_m);
  const int m = TimeSamplesPerWindow(exposure, speed_px_s);
  const std::vector<RowBand> bands = Bands(exposure, height, speed_px_s);

  // The instants: no PSF (spread once, on the integrated frame) and no exposure of their own.
  SceneDesc instant = scene;
  instant.optics = OpticsDesc{};
  instant.exposure.reset();
  const bool wants_l1 = scene.outputs.labels.count("l1") > 0;
  std::set<std::string> maps = scene.outputs.labels;
  maps.erase("l1");
  // One band is the whole frame: its middle instant gives the L1 record too.
  const bool l1_from_middle = wants_l1 && bands.size() == 1;

  RenderedFrame frame;
  cv::Mat sum = cv::Mat::zeros(height, width, CV_64FC1);
  for (const RowBand& band : bands) {
    const double band_centre_s =
        exposure.rolling_shutter
            ? (band.first_row + 0.5 * (band.rows - 1) - 0.5 * (height - 1)) * exposure.row_time_s
            : 0.0;
    SceneDesc band_scene = instant;
    if (band.rows != height)
      band_scene.camera = RowBandCamera(scene.camera, band.first_row, band.rows);
    for (int k = 0; k < m; ++k) {
      const bool middle = k == m / 2;
      SceneDesc at = band_scene;
      at.outputs.labels = middle ? maps : std::set<std::string>{};
      if (middle && l1_from_middle) at.outputs.labels.insert("l1");
      const double t_s = band_centre_s + ((k + 0.5) / m - 0.5) * exposure.duration_s;
      RenderedFrame part = render(at, SampleAt(sample, t_s));
      cv::Mat band_sum = sum.rowRange(band.first_row, band.first_row + band.rows);
      cv::Mat radiance64;
      part.radiance.convertTo(radiance64, CV_64F);
      band_sum += radiance64;
      AddStats(part.stats, frame.stats);
      if (middle) {
        frame.stats.hit_pixels += part.stats.hit_pixels;
        for (const auto& [name, map] : part.labels) {
          PasteRows(map, band.first_row, height, frame.labels[name]);
        }
        if (l1_from_middle) frame.l1 = std::move(part.l1);
      }
    }
  }
  sum.convertTo(frame.radiance, CV_32F, 1.0 / m);
  if (wants_l1 && !l1_from_middle) {
    // Rows at their own times: the record of the whole frame at the pose's time.
    SceneDesc at = instant;
    at.outputs.labels = {"l1"};
    RenderedFrame part = render(at, sample);
    AddStats(part.stats, frame.stats);
    frame.l1 = std::move(part.l1);
  }
  if (wants_l1) {
    frame.l1["exposure"] = {{"duration_s", exposure.duration_s},
                            {"shutter", exposure.rolling_shutter ? "rolling" : "global"},
                            {"time_samples_per_window", m},
                            {"row_bands", bands.size()},
                            {"image_speed_bound_px_s", speed_px_s}};
  }
  frame.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return frame;
}

void AddFrameTransferSmear(const ExposureDesc& exposure, cv::Mat& image) {
  if (exposure.frame_transfer_s <= 0 || image.empty()) return;
  CV_Assert(image.type() == CV_32FC1);
  cv::Mat column_mean;
  cv::reduce(image, column_mean, 0, cv::REDUCE_AVG, CV_64F);
  const double ratio = exposure.frame_transfer_s / exposure.duration_s;
  for (int r = 0; r < image.rows; ++r) {
    float* row = image.ptr<float>(r);
    for (int c = 0; c < image.cols; ++c) {
      row[c] = static_cast<float>(row[c] + ratio * column_mean.at<double>(0, c));
    }
  }
}

}  // namespace celestim
