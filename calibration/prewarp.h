// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Pre-warp: the screen image that makes the camera see a render at its own pixels.
//
// Camera pixel u sees screen point M(u); so the screen must show S(s) = R(render pixel of the
// camera pixel that sees s). Per screen pixel s (precomputed once): camera pixel c(s) from the
// dense screen → camera map, the ray camera.Unproject(c(s)) of the calibrated camera, and the
// render pixel render_camera.Project(ray) — so a render made with another camera model (e.g.
// ideal pinhole) is resampled to what the real camera sees. Per frame: one bilinear remap, the
// flat-field gain (photometric part, ≤ 1) and quantisation to 16 bits; the display applies the
// LUT (Presentation()). Screen pixels the camera does not see show `background_level`.
//
// Thread safety: Apply() is const and may run concurrently.

#include <opencv2/core.hpp>

#include "calibration/calibration_file.h"
#include "core/camera_model.h"
#include "display/presentation.h"

namespace celestim {

struct PreWarpOptions {
  // Render value of full scale: 1 for float renders in [0, 1]; 8/16-bit renders use their
  // type's full scale whatever this says.
  double render_full_scale = 1.0;
  double background_level = 0.0;  // linear level outside the camera's view
  bool dither = false;            // passed to the display's presentation
};

class PreWarp {
 public:
  // Throws InputError when the calibration has no dense geometric part.
  PreWarp(const Calibration& calibration,
          const CameraModel& render_camera,
          const PreWarpOptions& options = {});

  // Render (CV_8UC1, CV_16UC1 or CV_32FC1 of the render camera's size) → screen image
  // (CV_16UC1, screen size, linear levels before the LUT).
  cv::Mat Apply(const cv::Mat& render) const;
  // Presentation for the display: centred, the photometric LUT (identity without a
  // photometric part), no markers.
  PresentationOptions Presentation() const;
  // Camera frame → rendered level ((DN − black) / dn_per_level); needs the photometric part.
  cv::Mat CameraToRenderLevel(const cv::Mat& frame) const;

  cv::Size screen_size() const { return map_x_.size(); }
  const cv::Mat& gain() const { return gain_; }

 private:
  PreWarpOptions options_;
  cv::Size render_size_;
  cv::Mat map_x_, map_y_;  // render pixel (OpenCV convention) per screen pixel, −1 if unseen
  cv::Mat gain_;           // CV_32FC1 per screen pixel
  std::optional<PhotometricCalibration> photometric_;
};

}  // namespace celestim
