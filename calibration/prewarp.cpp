// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "calibration/prewarp.h"

#include <cmath>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/image_io.h"

namespace celestim {

PreWarp::PreWarp(const Calibration& calibration,
                 const CameraModel& render_camera,
                 const PreWarpOptions& options)
    : options_(options),
      render_size_(render_camera.width(), render_camera.height()),
      photometric_(calibration.photometric) {
  if (!calibration.geometric || calibration.geometric->screen_to_camera_x.empty()) {
    throw InputError("pre-warp needs a calibration with a dense geometric part");
  }
  const GeometricCalibration& g = *calibration.geometric;
  const cv::Size screen = g.screen_to_camera_x.size();
  map_x_.create(screen, CV_32FC1);
  map_y_.create(screen, CV_32FC1);
  gain_.create(screen, CV_32FC1);
  const bool same_camera =
      render_camera.width() == g.camera.width() && render_camera.height() == g.camera.height() &&
      render_camera.fx() == g.camera.fx() && render_camera.fy() == g.camera.fy() &&
      render_camera.cx() == g.camera.cx() && render_camera.cy() == g.camera.cy() &&
      render_camera.distortion().k1 == g.camera.distortion().k1 &&
      render_camera.distortion().k2 == g.camera.distortion().k2 &&
      render_camera.distortion().k3 == g.camera.distortion().k3 &&
      render_camera.distortion().p1 == g.camera.distortion().p1 &&
      render_camera.distortion().p2 == g.camera.distortion().p2;
  cv::parallel_for_(cv::Range(0, screen.height), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      const float* cx = g.screen_to_camera_x.ptr<float>(r);
      const float* cy = g.screen_to_camera_y.ptr<float>(r);
      float* mx = map_x_.ptr<float>(r);
      float* my = map_y_.ptr<float>(r);
      float* gain = gain_.ptr<float>(r);
      for (int c = 0; c < screen.width; ++c) {
        mx[c] = my[c] = -1;
        gain[c] = 1;
        if (!std::isfinite(cx[c]) || !std::isfinite(cy[c])) continue;
        Eigen::Vector2d render_px(cx[c], cy[c]);
        if (!same_camera) {
          const auto p = render_camera.Project(g.camera.Unproject(render_px));
          if (!p) continue;
          render_px = *p;
        }
        // OpenCV samples with pixel centres at integers.
        mx[c] = static_cast<float>(render_px.x() - 0.5);
        my[c] = static_cast<float>(render_px.y() - 0.5);
        if (photometric_) gain[c] = static_cast<float>(photometric_->GainAt(cx[c], cy[c]));
      }
    }
  });
}

cv::Mat PreWarp::Apply(const cv::Mat& render) const {
  if (render.empty() || render.channels() != 1 || render.size() != render_size_) {
    throw InputError("pre-warp: the render must be a single-channel " +
                     std::to_string(render_size_.width) + "x" +
                     std::to_string(render_size_.height) + " image");
  }
  const auto unit = UnitScaleOfDepth(render.depth());
  if (!unit) throw InputError("pre-warp: renders must be 8-bit, 16-bit or float");
  const double scale = render.depth() == CV_32F ? 1.0 / options_.render_full_scale : *unit;
  cv::Mat level;
  render.convertTo(level, CV_32F, scale);
  cv::Mat warped;
  cv::remap(level,
            warped,
            map_x_,
            map_y_,
            cv::INTER_LINEAR,
            cv::BORDER_CONSTANT,
            cv::Scalar(options_.background_level));
  cv::multiply(warped, gain_, warped);
  cv::Mat screen;
  warped.convertTo(screen, CV_16U, 65535.0);  // saturating: levels outside [0, 1] are clipped
  return screen;
}

PresentationOptions PreWarp::Presentation() const {
  PresentationOptions p;
  p.centered = true;
  if (photometric_) p.lut = photometric_->lut;
  p.dither = options_.dither;
  p.background_level = 0;
  return p;
}

cv::Mat PreWarp::CameraToRenderLevel(const cv::Mat& frame) const {
  if (!photometric_) throw InputError("pre-warp: the calibration has no photometric part");
  return photometric_->ToRenderedLevel(frame);
}

}  // namespace celestim
