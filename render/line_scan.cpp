// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/line_scan.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/errors.h"
#include "render/psf.h"

namespace celestim {
namespace {

void PasteRow(const cv::Mat& row, int r, int height, cv::Mat* frame) {
  if (frame->empty()) *frame = cv::Mat::zeros(height, row.cols, row.type());
  row.copyTo(frame->row(r));
}

// The nearer point where the ray (origin, unit direction) meets the sphere, if it does ahead.
std::optional<Eigen::Vector3d> RayMeetsSphere(const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& direction,
                                              const Eigen::Vector3d& centre,
                                              double radius) {
  const Eigen::Vector3d oc = origin - centre;
  const double b = direction.dot(oc);
  const double disc = b * b - (oc.squaredNorm() - radius * radius);
  if (disc < 0) return std::nullopt;
  double t = -b - std::sqrt(disc);
  if (t < 0) t = -b + std::sqrt(disc);
  if (t < 0) return std::nullopt;
  return origin + t * direction;
}

// Rows sampled to find where the frame's ground lines fall: about 64, the first and last.
std::vector<std::size_t> SampledRows(std::size_t count) {
  const std::size_t step = std::max<std::size_t>(1, count / 64);
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < count; r += step) rows.push_back(r);
  if (rows.back() != count - 1) rows.push_back(count - 1);
  return rows;
}

}  // namespace

std::optional<LineScanFrameView> FrameViewOfLineScan(const Renderer& renderer,
                                                     const SceneDesc& scene,
                                                     const std::vector<GeometrySample>& rows) {
  const CameraModel& line = scene.camera;
  const GeometrySample& middle = rows[rows.size() / 2];
  const Eigen::Matrix3d middle_from_inertial =
      middle.camera.orientation.toRotationMatrix().transpose();
  double v_min = std::numeric_limits<double>::infinity();
  double v_max = -std::numeric_limits<double>::infinity();
  for (const std::size_t r : SampledRows(rows.size())) {
    const GeometrySample& row = rows[r];
    if (row.bodies.size() != middle.bodies.size()) return std::nullopt;
    for (const double u : {0.0, 0.5 * line.width(), double(line.width())}) {
      const Eigen::Vector3d ray = row.camera.orientation * line.Unproject({u, 0.5 * line.height()});
      if (!ray.allFinite()) continue;
      for (std::size_t b = 0; b < row.bodies.size(); ++b) {
        const int body = static_cast<int>(b);
        for (const double radius :
             {renderer.BodyEquivalentRadiusM(body), renderer.BodyExtentRadiusM(body)}) {
          const std::optional<Eigen::Vector3d> ground =
              RayMeetsSphere(row.camera.position_m, ray, row.bodies[b].position_m, radius);
          if (!ground) continue;
          // The ground point carried with the body to the middle row's time, seen from there.
          const Eigen::Vector3d in_body =
              row.bodies[b].orientation.conjugate() * (*ground - row.bodies[b].position_m);
          const Eigen::Vector3d at_middle =
              middle.bodies[b].orientation * in_body + middle.bodies[b].position_m;
          const std::optional<Eigen::Vector2d> px =
              line.Project(middle_from_inertial * (at_middle - middle.camera.position_m));
          if (!px) continue;
          v_min = std::min(v_min, px->y());
          v_max = std::max(v_max, px->y());
        }
      }
    }
  }
  if (!(v_max >= v_min)) return std::nullopt;
  // Pixels beyond the ground lines on either side, for the bodies' relief between the spheres.
  const double margin_px = 16.0 + 0.05 * (v_max - v_min);
  const double height_px = std::ceil(v_max - v_min + 2.0 * margin_px);
  if (height_px > 4.0 * static_cast<double>(rows.size()) + 256.0) return std::nullopt;
  LineScanFrameView view;
  view.scene = scene;
  view.scene.camera = CameraModel(line.width(),
                                  static_cast<int>(height_px),
                                  line.fx(),
                                  line.fy(),
                                  line.cx(),
                                  line.cy() + margin_px - v_min,
                                  line.distortion());
  view.sample = middle;
  return view;
}

RenderedFrame RenderLineScan(Renderer& renderer,
                             const SceneDesc& scene,
                             const std::vector<GeometrySample>& rows,
                             const std::function<void(int row)>& on_row) {
  if (scene.camera.height() != 1)
    throw InputError("line-scan render: the camera must be the detector line (1 px high), not " +
                     std::to_string(scene.camera.height()));
  if (rows.empty()) throw InputError("line-scan render: no rows");
  if (scene.optics.psf.size() > 1)
    throw InputError(
        "line-scan render: a field-dependent PSF (optics.psf with several field radii) is not "
        "supported: a line-scan frame's field is the detector line alone; give one PSF");
  const auto start = std::chrono::steady_clock::now();
  const int height = static_cast<int>(rows.size());
  // The optics spread the image at the focal plane in both directions; along track a push-broom
  // maps that spread onto successive rows. So the PSF is applied to the stacked frame, not to
  // each one-pixel-high row.
  SceneDesc row_scene = scene;
  row_scene.optics.psf.clear();
  RenderedFrame frame;
  // Sub-facet detail is built once for the frame: per row, a one-pixel-high view would rebuild
  // the surface under it 400 times for LRO NAC's 400 rows.
  struct HeldDetail {
    Renderer& renderer;
    bool held = false;
    ~HeldDetail() {
      if (held) renderer.ReleaseHeldDetail();
    }
  } held{renderer};
  if (renderer.HasDetail()) {
    if (const std::optional<LineScanFrameView> view = FrameViewOfLineScan(renderer, scene, rows)) {
      const RenderStats built = renderer.HoldDetail(view->scene, view->sample);
      held.held = true;
      frame.stats.amplified_triangles = built.amplified_triangles;
      frame.stats.amplify_seconds = built.amplify_seconds;
    } else {
      spdlog::warn(
          "line-scan render: the rows' ground lines could not be bounded in one view (no row's "
          "rays meet a body, or they span over 4× the rows): sub-facet detail is built per row");
    }
  }
  for (int r = 0; r < height; ++r) {
    RenderedFrame row = renderer.Render(row_scene, rows[r]);
    PasteRow(row.radiance, r, height, &frame.radiance);
    for (const auto& [name, map] : row.labels) PasteRow(map, r, height, &frame.labels[name]);
    frame.stats.primary_rays += row.stats.primary_rays;
    frame.stats.shadow_rays += row.stats.shadow_rays;
    frame.stats.bounce_rays += row.stats.bounce_rays;
    frame.stats.hit_pixels += row.stats.hit_pixels;
    frame.stats.point_bodies = std::max(frame.stats.point_bodies, row.stats.point_bodies);
    if (!held.held) {
      frame.stats.amplified_triangles =
          std::max(frame.stats.amplified_triangles, row.stats.amplified_triangles);
      frame.stats.amplify_seconds += row.stats.amplify_seconds;
    }
    if (r == height / 2 && !row.l1.is_null()) {
      frame.l1 = std::move(row.l1);
      frame.l1["line_scan"] = {{"rows", height}, {"record_of_row", r}};
    }
    if (on_row) on_row(r);
  }
  if (scene.optics.HasPsf()) {
    const CameraModel& line = scene.camera;
    const CameraModel frame_camera(
        line.width(), height, line.fx(), line.fy(), line.cx(), 0.5 * height, line.distortion());
    frame.radiance = PsfOperator(scene.optics, frame_camera).Apply(frame.radiance);
  }
  frame.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return frame;
}

}  // namespace celestim
