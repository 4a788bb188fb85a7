// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The optics' point-spread function applied to focal-plane radiance (core/optics.h describes
// it). Renderer::Render applies the scene's PSF after tracing and after depositing point
// sources, so the radiance, electrons and image outputs all hold it; labels stay exact.
//
// Kernels are normalised to Σ = 1 and the convolution mirrors the image at its borders
// (OpenCV's BORDER_REFLECT_101): a uniform surface filling the frame stays uniform up to the
// edge, and energy is conserved exactly for light at least a kernel radius inside the frame.

#include <opencv2/core.hpp>
#include <vector>

#include "core/camera_model.h"
#include "core/optics.h"

namespace celestim {

// Normalised Airy intensity of an aperture with central obscuration ε at v = π D sin θ / λ:
// [2J1(v)/v − ε² 2J1(εv)/(εv)]² / (1 − ε²)², 1 at v = 0.
double AiryIntensity(double v, double central_obscuration);

// The integral of a unit-σ-scaled Gaussian over each pixel i ∈ [−R, R] (erf differences),
// normalised to Σ = 1: CV_64FC1, (2R + 1) × 1. σ = 0 gives a delta.
cv::Mat PixelIntegratedGaussian(double sigma_px, int radius_px);

// The PSF's kernel in image pixels: CV_64FC1, odd × odd, centred, Σ = 1. The pixel angular
// scale is 1 / f (f = √(fx fy) of `camera`, in pixels). Gaussians are sampled as the integral
// of the Gaussian over each pixel (erf differences) out to ±4σ; the Airy pattern is integrated
// over each pixel on a sub-grid fine enough for its rings, out to the 10th dark ring (the
// energy beyond it, about 1 %, is folded back by the normalisation).
cv::Mat PsfKernel(const PsfDesc& psf, const CameraModel& camera);

// Optics with one Gaussian PSF of σ px everywhere; no PSF for σ = 0.
OpticsDesc GaussianOptics(double sigma_px);

class PsfOperator {
 public:
  PsfOperator(const OpticsDesc& optics, const CameraModel& camera);

  bool empty() const { return kernels_.empty(); }
  // The spread image (CV_32FC1) of a CV_32FC1 radiance image of the camera's size.
  cv::Mat Apply(const cv::Mat& radiance) const;

 private:
  // Share of each pixel's energy that goes through PSF i (field-dependent PSFs only).
  cv::Mat FieldWeight(std::size_t i) const;
  cv::Mat Convolve(std::size_t i, const cv::Mat& image) const;

  CameraModel camera_;
  std::vector<double> field_radii_;
  std::vector<cv::Mat> kernels_;  // CV_32FC1
  // Separable Gaussian components of PSF i (empty when its kernel is not a Gaussian sum).
  std::vector<std::vector<GaussianComponent>> gaussians_;
};

}  // namespace celestim
