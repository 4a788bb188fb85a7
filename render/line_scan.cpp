// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/line_scan.h"

#include <chrono>

#include "core/errors.h"

namespace celestim {
namespace {

void PasteRow(const cv::Mat& row, int r, int height, cv::Mat* frame) {
  if (frame->empty()) *frame = cv::Mat::zeros(height, row.cols, row.type());
  row.copyTo(frame->row(r));
}

}  // namespace

RenderedFrame RenderLineScan(const Renderer& renderer,
                             const SceneDesc& scene,
                             const std::vector<GeometrySample>& rows,
                             const std::function<void(int row)>& on_row) {
  if (scene.camera.height() != 1)
    throw InputError("line-scan render: the camera must be the detector line (1 px high), not " +
                     std::to_string(scene.camera.height()));
  if (rows.empty()) throw InputError("line-scan render: no rows");
  const auto start = std::chrono::steady_clock::now();
  const int height = static_cast<int>(rows.size());
  RenderedFrame frame;
  for (int r = 0; r < height; ++r) {
    RenderedFrame row = renderer.Render(scene, rows[r]);
    PasteRow(row.radiance, r, height, &frame.radiance);
    for (const auto& [name, map] : row.labels) PasteRow(map, r, height, &frame.labels[name]);
    frame.stats.primary_rays += row.stats.primary_rays;
    frame.stats.shadow_rays += row.stats.shadow_rays;
    frame.stats.bounce_rays += row.stats.bounce_rays;
    frame.stats.hit_pixels += row.stats.hit_pixels;
    frame.stats.point_bodies = std::max(frame.stats.point_bodies, row.stats.point_bodies);
    if (r == height / 2 && !row.l1.is_null()) {
      frame.l1 = std::move(row.l1);
      frame.l1["line_scan"] = {{"rows", height}, {"record_of_row", r}};
    }
    if (on_row) on_row(r);
  }
  frame.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return frame;
}

}  // namespace celestim
