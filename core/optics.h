// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The optics' point-spread function, as a Scene file describes it ("optics" block,
// docs/config.md). The PSF spreads the focal-plane radiance before the sensor sees it
// (render/psf.h applies it); a scene without an "optics" block has none and pays nothing.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace celestim {

struct GaussianComponent {
  GaussianComponent(double weight_in, double sigma_px_in)
      : weight(weight_in), sigma_px(sigma_px_in) {}
  double weight;    // fraction of the energy, > 0 (the components' weights sum to 1)
  double sigma_px;  // standard deviation in image pixels, ≥ 0 (0: a delta)
};

struct PsfDesc {
  enum class Kind {
    kGaussian,     // one Gaussian: gaussians[0] with weight 1
    kGaussianSum,  // Σ weight_i · Gaussian(σ_i), e.g. a core and a halo
    kAiry,         // diffraction of a circular aperture, optionally with a central obscuration
    kImage,        // a measured PSF image
  };
  Kind kind = Kind::kGaussian;
  std::vector<GaussianComponent> gaussians;  // kGaussian, kGaussianSum
  // kAiry: I(v) = [2J1(v)/v − ε² 2J1(εv)/(εv)]² / (1 − ε²)², v = π D sin θ / λ, with θ the angle
  // from the PSF's centre; the first dark ring of an unobscured aperture is at 1.21967 λ/D.
  double aperture_diameter_m = 0;
  double wavelength_nm = 0;
  double central_obscuration = 0;  // ε: obscuration diameter / aperture diameter, in [0, 1)
  // kImage: the file, its samples per image pixel, and the kernel it gives at the image's pixel
  // scale (loaded and checked when the Scene file is read: LoadPsfImage).
  std::string file;
  int oversampling = 1;
  cv::Mat kernel;  // CV_64FC1, odd × odd, Σ = 1
};

// A PSF valid at one distance from the principal point. field_radius is that distance over the
// distance from the principal point to the farthest image corner (0 at the centre, 1 at that
// corner).
struct FieldPsf {
  FieldPsf(double field_radius_in, PsfDesc psf_in)
      : field_radius(field_radius_in), psf(std::move(psf_in)) {}
  double field_radius;
  PsfDesc psf;
};

struct OpticsDesc {
  // Empty: no PSF. One entry: the same PSF everywhere. Several (field_radius increasing): each
  // pixel's energy is split between the two PSFs whose radii bracket it, linearly in radius
  // (beyond the first and last radius: that PSF alone), so the PSF varies continuously over the
  // field and energy is conserved exactly.
  std::vector<FieldPsf> psf;
  bool HasPsf() const { return !psf.empty(); }
};

// The kernel of a measured PSF at the image's pixel scale: `path` (PNG, TIFF; 8/16-bit or
// float, one channel) holds `oversampling` samples per image pixel along each axis, its centre
// is the centre of the file, and its size must be an odd number of image pixels (e.g. 4 × 15 =
// 60 samples at oversampling 4). Blocks of oversampling × oversampling samples are summed and
// the kernel normalised to Σ = 1. Throws InputError naming the file for a missing or unreadable
// file, a bad size, negative or non-finite values, or a zero sum.
cv::Mat LoadPsfImage(const std::string& path, int oversampling);

}  // namespace celestim
