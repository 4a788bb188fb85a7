// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Exposure timing (SceneDesc::exposure, docs/config.md "Exposure timing"): a frame integrated
// over its exposure while the camera and the bodies move at the Geometry's rates.
//
// * Time samples: each window of duration_s is sampled at m odd, evenly spaced times (midpoint
//   rule), m chosen so that the image moves at most max_step_px between two of them under an
//   upper bound of the image speed; the middle one is the window's centre, where the labels are
//   evaluated.
// * Rolling shutter: row r's window is centred (r − (H − 1)/2) · row_time_s after the frame's
//   (so the middle row is the pose's time). Consecutive rows whose centres differ by less than
//   max_step_px of image motion form a band rendered at the band's middle time through a camera
//   of those rows only; a still scene is one band, a fast one a band per row.
// * Frame-transfer smear: while the charge crosses the image area (frame_transfer_s) every pixel
//   keeps collecting, so each column gains frame_transfer_s / duration_s times its mean.
// Only what a scene sets is computed: without rates, a global shutter and no smear, the frame is
// one instant, as without an exposure block.

#include <functional>
#include <vector>

#include "core/scene_description.h"
#include "render/renderer.h"

namespace celestim {

// The sample's poses `dt_s` later (Pose::At).
GeometrySample SampleAt(const GeometrySample& sample, double dt_s);

// An upper bound of the image speed of a sample, px/s: the camera's rotation, and each body's
// velocity relative to the camera and spin seen at its nearest point (the bounding radius).
double ImageSpeedBoundPxPerS(const SceneDesc& scene,
                             const GeometrySample& sample,
                             const std::vector<double>& body_radii_m);

// m for a window of `exposure.duration_s` at `speed_px_s`: odd, in [1, max_time_samples].
int TimeSamplesPerWindow(const ExposureDesc& exposure, double speed_px_s);

// Rows [first_row, first_row + rows) of `camera` as a camera of their own: each pixel keeps its
// ray (same intrinsics and distortion, principal point moved up by first_row).
CameraModel RowBandCamera(const CameraModel& camera, int first_row, int rows);

// True when the scene's exposure asks for more than one instant at its pose time.
bool NeedsTimeIntegration(const SceneDesc& scene, const GeometrySample& sample);

// One instant of the scene (Renderer's tracer, without PSF).
using InstantRender = std::function<RenderedFrame(const SceneDesc&, const GeometrySample&)>;

// The frame integrated over the exposure from instants of `render` (the scene's PSF and smear
// are left to the caller). Labels and the L1 record are those of the windows' middle times; the
// L1 record gains an "exposure" entry (time samples, bands, the speed bound).
RenderedFrame RenderExposure(const SceneDesc& scene,
                             const GeometrySample& sample,
                             const std::vector<double>& body_radii_m,
                             const InstantRender& render);

// Frame-transfer smear on a radiance (or electron) image: linear, so either gives the same.
void AddFrameTransferSmear(const ExposureDesc& exposure, cv::Mat& image);

}  // namespace celestim
