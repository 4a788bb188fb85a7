// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Fitted photometry: the reflectance-model parameters, PSF width, brightness scale and offset
// (and optionally a sub-pixel shift) that make a render of the scene best match a real frame,
// by nonlinear least squares (Levenberg–Marquardt, Eigen's unsupported module, with central
// differences).
//
// The geometry is rendered once: the incidence, emission and phase angles and the lit mask of
// every (sub-)pixel, at `supersampling` × the frame's resolution. The forward model is then
//   predicted = scale · bin(PSF_σ ∗ I/F(μ₀, μ, g; θ) · lit) + offset   (shifted by (dx, dy))
// on the frame's [0, 1] scale, so each evaluation costs a pass over the pixels and a blur, not
// a render. I/F is the model's radiance factor (render/photometric_models.h).
//
// What the frame can tell: an unknown DN calibration makes albedo and gain one factor, so the
// fit reports `scale` (the [0, 1] value of I/F = 1, i.e. gain × irradiance / π / full scale)
// and keeps the model's albedo where it started; with a known calibration the albedo is
// scale / nominal_scale × albedo (FitResult::Albedo).

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/render_job.h"

namespace celestim {

struct FitOptions {
  // The model and the start of its parameters; every numeric parameter except "albedo" is
  // fitted unless listed in `fixed_parameters`.
  ReflectanceDesc model{"lambert", {{"albedo", 0.1}}};
  std::vector<std::string> fixed_parameters;
  double scale_start = 1.0;  // 0: from the frames' means over the lit surface
  double offset_start = 0.0;
  bool fit_psf = true;
  double psf_sigma_start_px = 1.0;  // in frame pixels
  bool fit_shift = false;           // refine the pose by a sub-pixel to few-pixel image shift
  double shift_start_x_px = 0, shift_start_y_px = 0;
  int supersampling = 1;  // angle maps at k × the frame's resolution, binned after the PSF
  int bin_factor = 1;     // compare at 1/N of the frame's resolution
  int border_px = 4;      // frame pixels left out along each edge (the shift and PSF reach in)
  int max_evaluations = 4000;
  int num_threads = 0;
};

struct FittedParameter {
  std::string name;
  double value = 0;
  double uncertainty = 0;  // 1σ from the residual and the Jacobian at the solution
  double start = 0;
};

struct FitResult {
  ReflectanceDesc model;                    // with the fitted parameters (albedo as it started)
  std::vector<FittedParameter> parameters;  // scale, offset, [psf_sigma_px], [shift], model's
  double scale = 1, offset = 0, psf_sigma_px = 0, shift_x_px = 0, shift_y_px = 0;
  double rms_start = 0, rms = 0;  // residual RMS on the [0, 1] scale, before and after
  int evaluations = 0;
  bool converged = false;
  std::string status;  // what Levenberg–Marquardt reported
  cv::Mat predicted;   // the fitted frame, CV_64FC1 on [0, 1], at the comparison resolution
  const FittedParameter& Parameter(const std::string& name) const;
};

// Fits `real` (any depth, read on [0, 1]; the frame the job's camera sees, NaN allowed and
// left out) with the job's first sample and first body. Throws InputError for bad options, a
// frame of another size than the camera, an unknown parameter name, or a body not in view.
FitResult FitPhotometry(const RenderJob& job, const cv::Mat& real, const FitOptions& options);

// Writes DIR/fit.json (every parameter with its uncertainty and start, the residuals, the
// status), DIR/body.json and DIR/scene.json (the job's files with the fitted model and a
// Gaussian optics PSF of the fitted width) and DIR/fit.png (real | fitted | |difference|).
void WriteFit(const FitResult& fit,
              const RenderJob& job,
              const cv::Mat& real,
              const std::string& dir);

}  // namespace celestim
